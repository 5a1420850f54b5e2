#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace robosync::transport {

using Vector = Eigen::VectorXd;
/// Nanoseconds on the swarm's common time base (virtual time in `robosync sim`, the steady or
/// wall clock in distributed runs). Integer so that time stamps compare exactly.
using TimeNs = std::int64_t;

[[nodiscard]] constexpr double to_seconds(TimeNs t) noexcept { return static_cast<double>(t) * 1e-9; }
[[nodiscard]] TimeNs from_seconds(double s) noexcept;

/// One robot's state as its peers see it. The plain struct every backend converts to and from
/// its wire type (idl/).
struct StateMessage {
  std::string robot_id;
  std::uint64_t incarnation = 0;  ///< random per agent process: a restarted agent starts over
  std::uint64_t sequence = 0;     ///< increases by one per published sample within an incarnation
  TimeNs source_time = 0;      ///< when the state was sampled, on the sender's clock
  Vector q;
  Vector qd;
  Vector qdd;
  /// Task-space state x, ẋ and the expected ẍ (the planar end-effector, 2 coordinates) in a
  /// task-space swarm; empty in a joint-space one. Peers couple on these, so robots with
  /// different joint counts can share a swarm.
  Vector x;
  Vector xd;
  Vector xdd;
};

/// One sample of the desired trajectory as distributed by the coordinator: q_d in a joint-space
/// swarm, x_d in a task-space one (the fields keep their names; their size is the trajectory's).
struct DesiredMessage {
  std::uint64_t sequence = 0;
  TimeNs source_time = 0;       ///< the instant this sample is meant for
  Vector q;
  Vector qd;
  Vector qdd;
};

enum class PeerEventKind { Up, Down };

/// Liveliness of a peer as the transport sees it (matching, liveliness lease, dropouts).
struct PeerEvent {
  std::size_t slot = 0;  ///< index into the peer list the endpoint was created with
  PeerEventKind kind = PeerEventKind::Up;
  TimeNs time = 0;
};

enum class CommandKind : std::uint8_t { Start = 1, Stop = 2 };

/// The coordinator's command to the swarm.
struct RunCommand {
  std::uint64_t run_id = 0;  ///< changes for every new run
  CommandKind kind = CommandKind::Start;
  TimeNs start_time = 0;     ///< common start instant on the swarm clock
  double duration_s = 0.0;
  std::string trajectory_yaml;  ///< the trajectory definition (the swarm file's `trajectory:` mapping)
};

enum class AgentPhase : std::uint8_t { Waiting = 0, Ready = 1, Running = 2, Done = 3, Failed = 4 };

/// What an agent reports about itself a few times per second.
struct AgentStatus {
  std::string robot_id;
  std::uint64_t incarnation = 0;
  TimeNs time = 0;
  AgentPhase phase = AgentPhase::Waiting;
  std::uint64_t run_id = 0;
  TimeNs run_start_time = 0;      ///< the run it is in, so a restarted coordinator can resume it
  double run_duration_s = 0.0;
  std::uint32_t peers_heard = 0;  ///< peers from which a valid sample arrived
  std::uint32_t peers_used = 0;   ///< peers in the coupling at the last step
  std::uint64_t steps = 0;
  std::uint64_t overruns = 0;
  double sync_error = 0.0;        ///< the agent's own view, from its peers' samples
  double tracking_error = 0.0;
  bool coordinator_alive = false;
};

}  // namespace robosync::transport
