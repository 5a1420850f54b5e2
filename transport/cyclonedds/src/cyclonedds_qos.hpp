#pragma once

// The Cyclone DDS backend's state-stream QoS in one place: the backend and the raw vendor
// ping-pong of `robosync latency` (cli/src/latency/) both set it from here. Internal: includes
// Cyclone's C headers.

#include <dds/dds.h>

#include <cmath>

#include "robosync/transport/dds.hpp"

namespace robosync::transport::cyclonedds_detail {

inline dds_duration_t duration(double s) { return static_cast<dds_duration_t>(std::llround(s * 1e9)); }

// QoS profiles: one place, writer and reader the same (only a writer offers liveliness, but the
// reader requests the same lease so the two match, with either vendor on the other side).
inline void stream_qos(dds_qos_t* q, const DdsConfig& c, bool with_liveliness) {
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  if (with_liveliness) {
    dds_qset_liveliness(q, DDS_LIVELINESS_MANUAL_BY_TOPIC, duration(c.lease_s));
    if (c.state_deadline_s > 0.0) dds_qset_deadline(q, duration(c.state_deadline_s));
  }
}

}  // namespace robosync::transport::cyclonedds_detail
