#pragma once

// The swarm file's `dds:` section as the Fast DDS backend's configuration (header-only: only the
// executables that link the backend include it).

#include "robosync/cli/swarm_spec.hpp"
#include "robosync/transport/fastdds.hpp"

namespace robosync::cli {

inline transport::DdsConfig dds_config(const SwarmSpec& s) {
  transport::DdsConfig c;
  c.domain_id = s.dds.domain;
  c.partition = s.name;  // swarms sharing a domain stay apart
  c.lease_s = s.dds.lease_s;
  // A state is due every period: a few missed ones are worth counting (deadline_missed).
  c.state_deadline_s = s.dds.deadline_s < 0.0 ? 5.0 * s.control_period_s : s.dds.deadline_s;
  c.transports = s.dds.transports == "shm"       ? transport::DdsTransports::Shm
                 : s.dds.transports == "builtin" ? transport::DdsTransports::Builtin
                                                 : transport::DdsTransports::Udp;
  c.loopback_only = s.dds.loopback_only;
  return c;
}

}  // namespace robosync::cli
