#pragma once

// `robosync scale`: real swarms of N agents (one process each, coupled all-to-all, in a ring or a
// star, started by `robosync launch`) at several control rates; per N: discovery time, overruns,
// peer sample age, CPU and wake-ups per agent, lost samples (docs/scale.md).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace robosync::lab {

/// One configuration of every process of a swarm; `robosync scale --variants` runs several side
/// by side, interleaved point by point, so that a noisy machine treats them alike.
struct ScaleVariant {
  std::string name;                 ///< as given on the command line: "fastdds", "cyclonedds+fifo", ...
  std::string middleware = "fastdds";
  std::string transports = "udp";   ///< dds.transports (Fast DDS)
  int fifo_priority = 0;            ///< realtime.fifo_priority of every agent's control thread
  std::string state_layout = "per_robot";  ///< dds.state_layout: per_robot | shared
  /// The coordinator's q_d stream [Hz] (runtime.desired_period); 0: every control period.
  int desired_hz = 0;
  /// Each agent's state stream [Hz] (runtime.state_period); 0: every control period.
  int state_hz = 0;
  /// middleware "udp" (no DDS, no robosync: the traffic's floor, udp_floor.hpp): a receive thread
  /// per process (+thread) instead of the loop draining its socket.
  bool receive_thread = false;
};

/// Parses `<middleware>[+udp|+shm][+fifo|+fifo=P][+shared|+per_robot][+desired=HZ][+state=HZ]` ("fastdds+fifo",
/// "cyclonedds+fifo=80+shared", "cyclonedds+fifo+desired=100+state=500"), or
/// `udp[+thread][+fifo|+fifo=P][+desired=HZ][+state=HZ]`:
/// the same swarm's traffic over plain UDP, without DDS or robosync (udp_floor.hpp).
/// "+fifo" takes `default_fifo` (50 when that is 0). Throws std::invalid_argument naming the bad part.
[[nodiscard]] ScaleVariant parse_scale_variant(const std::string& spec, int default_fifo = 0);

struct ScaleOptions {
  std::filesystem::path out;
  std::vector<int> agents{2, 4, 8, 16, 32};
  std::vector<int> rates{1000, 100};  ///< control rates, Hz
  double duration_s = 4.0;            ///< run length of each swarm
  std::string middleware = "fastdds";
  std::string transports = "udp";     ///< dds.transports
  int fifo_priority = 0;              ///< realtime.fifo_priority of the agents (0: normal scheduling)
  std::string topology = "all-to-all";  ///< the coupling graph: all-to-all | ring | star
  /// Variant specs (parse_scale_variant); empty: one variant from middleware, transports and
  /// fifo_priority. The first one is the baseline of `largest_n_under_1pct_overruns`.
  std::vector<std::string> variants;
  /// Runs of every point; N holds when the median overrun share of its runs is under 1 %.
  int repeats = 1;
  int domain = 0;
  bool plots = true;
  std::string command_line;
};

/// Writes DIR/n<N>_<rate>hz/ (the launch run: swarm.yaml, per-robot CSV/JSON/logs, its
/// summary.json), DIR/scale.csv, DIR/summary.json and DIR/scale.png. Returns the exit status.
int run_scale(const ScaleOptions& o);

/// The swarm file of one point: N two-link arms coupled by `topology`, a sinusoid.
[[nodiscard]] std::string scale_swarm_yaml(const std::string& name, int agents, int rate_hz, double duration_s,
                                           int domain, const ScaleVariant& variant, const std::string& topology = "all-to-all");

/// The machine's own floor at `rate_hz`: a lone thread that only sleeps to each absolute deadline
/// (the agents' loop with no work and no DDS), for `duration_s`, under SCHED_FIFO `fifo_priority`
/// (0: normal scheduling). {"overrun_pct", "wakeup_lateness_us": {p50, p99, max, ...},
/// "fifo_priority", "refused": [...]}: what any agent on this machine starts from.
[[nodiscard]] nlohmann::json measure_scheduling_floor(int rate_hz, double duration_s, int fifo_priority);

}  // namespace robosync::lab
