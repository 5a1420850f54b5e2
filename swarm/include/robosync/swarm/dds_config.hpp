#pragma once

// The swarm file's `dds:` section as the DDS backends' configuration, and the choice of backend
// (header-only: only the executables that link robosync_transport_dds include it).

#include <optional>
#include <stdexcept>
#include <string>

#include "robosync/swarm/security.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/transport/dds.hpp"

namespace robosync::swarm {

/// `participant`: the robot id or kCoordinatorParticipant whose credentials a secured swarm uses
/// (security.hpp); unused when the swarm is not secured.
inline transport::DdsConfig dds_config(const SwarmSpec& s, const std::string& participant) {
  transport::DdsConfig c;
  c.domain_id = s.dds.domain;
  c.partition = s.name;  // swarms sharing a domain stay apart
  c.lease_s = s.dds.lease_s;
  // A state is due every state period (runtime.state_period, else every control period): a few
  // missed ones are worth counting (deadline_missed). Five of them, not five control periods: a
  // deadline the stream's own gaps reach would count every sample, and Cyclone's writer wakes its
  // timed-event thread about once per deadline whatever it writes (docs/scale.md).
  c.state_deadline_s =
      s.dds.deadline_s < 0.0 ? 5.0 * s.control_period_s * static_cast<double>(s.state_every()) : s.dds.deadline_s;
  c.transports = s.dds.transports == "shm"       ? transport::DdsTransports::Shm
                 : s.dds.transports == "builtin" ? transport::DdsTransports::Builtin
                                                 : transport::DdsTransports::Udp;
  c.loopback_only = s.dds.loopback_only;
  c.discovery = s.dds.discovery;
  // Per-robot partitions let each agent subscribe to its coupled peers only; per-robot publish
  // rights (security) need them too.
  c.robot_partitions = s.dds.secured() || s.dds.state_layout == "per_robot";
  if (s.dds.secured()) c.security = security_files(s, participant);
  for (const auto& r : s.robots) c.robots.push_back(r.id);
  return c;
}

/// `name` as a middleware; throws std::invalid_argument for anything but fastdds | cyclonedds.
inline transport::Middleware middleware_named(const std::string& name) {
  const auto m = transport::parse_middleware(name);
  if (!m) throw std::invalid_argument("unknown middleware '" + name + "' (fastdds | cyclonedds)");
  return *m;
}

/// The middleware of robot `robot` (an index into s.robots), or of the coordinator when
/// robot < 0: the command line's `--middleware` wins, then robots[i].middleware, then
/// dds.middleware.
inline transport::Middleware middleware_for(const SwarmSpec& s, int robot, const std::optional<std::string>& override_name) {
  if (override_name) return middleware_named(*override_name);
  if (robot >= 0 && !s.robots[static_cast<std::size_t>(robot)].middleware.empty()) {
    return middleware_named(s.robots[static_cast<std::size_t>(robot)].middleware);
  }
  return middleware_named(s.dds.middleware);
}

}  // namespace robosync::swarm
