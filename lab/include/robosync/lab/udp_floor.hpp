#pragma once

// The traffic of a robosync swarm with nothing of robosync or DDS in it: N processes that wake at
// the control rate and send a joint-state-sized datagram over plain UDP on loopback to the same
// peers as the swarm's coupling graph, and a coordinator process that sends each a desired
// sample. `robosync scale --variants udp,...` runs it beside the real swarms: the overruns,
// wake-ups and CPU that this machine costs for that many processes and datagrams, which no DDS
// choice can go below.

#include <nlohmann/json.hpp>
#include <vector>

namespace robosync::lab {

struct UdpFloorOptions {
  int rate_hz = 1000;
  double duration_s = 4.0;
  /// peers[i]: whom agent i sends its state to and hears from (the swarm's coupling graph).
  std::vector<std::vector<int>> peers;
  int joints = 2;             ///< the datagram carries q, q̇, q̈ of this many joints
  int fifo_priority = 0;      ///< SCHED_FIFO of each agent's loop thread (0: normal scheduling)
  /// false: each loop drains its socket itself (one thread, no hand-off: the cheapest design);
  /// true: a blocking receive thread per process, as the DDS vendors have.
  bool receive_thread = false;
  int desired_every = 1;      ///< the coordinator sends every this many steps
  int state_every = 1;        ///< each agent sends every this many steps
};

/// Forks the N agents and the coordinator (call it from a single-threaded process, as `robosync
/// scale` is: a forked child only has the calling thread), waits for them, and reduces their counts to the
/// fields of a `robosync scale` row: steps, overruns, overrun_pct, samples_received, samples_lost,
/// lost_pct, cpu_pct_per_agent {median, max}, coordinator_cpu_pct, per_step {wakeups, switches,
/// control_wakeups}, peer_age_us {p50, p99, p99_max}, realtime_refused, ok.
[[nodiscard]] nlohmann::json run_udp_floor(const UdpFloorOptions& o);

}  // namespace robosync::lab
