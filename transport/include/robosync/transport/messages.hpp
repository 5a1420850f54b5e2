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

/// One robot's joint state as its peers see it. The plain struct every backend converts to
/// and from its wire type (idl/).
struct StateMessage {
  std::string robot_id;
  std::uint64_t sequence = 0;  ///< increases by one per published sample
  TimeNs source_time = 0;      ///< when the state was sampled, on the sender's clock
  Vector q;
  Vector qd;
  Vector qdd;
};

/// One sample of the desired trajectory q_d as distributed by the coordinator.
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

}  // namespace robosync::transport
