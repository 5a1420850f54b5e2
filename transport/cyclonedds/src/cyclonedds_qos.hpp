#pragma once

// The Cyclone DDS backend's state-stream QoS in one place: the backend and the raw vendor
// ping-pong of `robosync latency` (cli/src/latency/) both set it from here. Internal: includes
// Cyclone's C headers.

#include <dds/dds.h>

#include <cmath>

#include "robosync/transport/dds.hpp"

namespace robosync::transport::cyclonedds_detail {

inline dds_duration_t duration(double s) { return static_cast<dds_duration_t>(std::llround(s * 1e9)); }

// QoS profiles: one place, writer and reader the same, as the Fast DDS backend's (fastdds_qos.hpp):
// best effort, volatile, keep last 1, and no liveliness or deadline asked or offered: the agent
// watches its peers' silence and deadlines from the samples' arrival times (PeerSlots), the same
// way with either vendor on either side.
inline void stream_qos(dds_qos_t* q, const DdsConfig& /*c*/) {
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
}

/// The state writer's: the stream's, offering manual-by-topic liveliness with the lease and the
/// deadline as before issue 19. No reader asks for them (any offer matches a reader that asks for
/// nothing), but Cyclone 0.10.2 is cheaper with them: without, its gc thread woke about once per
/// write (1.1 wake-ups per step against 0.24, 4 agents at 1 kHz; docs/scale.md, "Wake-ups").
inline void state_writer_qos(dds_qos_t* q, const DdsConfig& c) {
  stream_qos(q, c);
  dds_qset_liveliness(q, DDS_LIVELINESS_MANUAL_BY_TOPIC, duration(c.lease_s));
  if (c.state_deadline_s > 0.0) dds_qset_deadline(q, duration(c.state_deadline_s));
}

}  // namespace robosync::transport::cyclonedds_detail
