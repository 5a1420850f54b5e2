#pragma once

// The Fast DDS backend's participant and state-stream QoS, in one place: the backend and the raw
// vendor ping-pong of `robosync latency` (cli/src/latency/) build their entities from these, so
// "the same QoS" is true by construction. Internal: includes Fast DDS headers.

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>

#include "robosync/transport/dds.hpp"

namespace robosync::transport::fastdds_detail {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

inline Duration_t duration(double s) {
  const auto sec = static_cast<std::int32_t>(std::floor(s));
  return {sec, static_cast<std::uint32_t>(std::llround((s - sec) * 1e9))};
}

/// The participant of every robosync process: discovery lease and the transports of `c`.
inline dds::DomainParticipantQos participant_qos(const DdsConfig& c, const std::string& name) {
  dds::DomainParticipantQos pqos = dds::PARTICIPANT_QOS_DEFAULT;
  pqos.name(name);
  auto& builtin = pqos.wire_protocol().builtin;
  // A killed process is unmatched after a few leases, not after Fast DDS's default 20 s. Not
  // after one lease: Fast DDS 2.9.1 aborts (PDP.cpp check_remote_participant_liveliness) under
  // load with a 0.1 s participant lease (docs/dds-topic-layout.md). A dead or hung peer is
  // detected faster anyway, by the state writers' liveliness and the agent's staleness check.
  const double participant_lease = std::max(3.0 * c.lease_s, 1.0);
  builtin.discovery_config.leaseDuration = duration(participant_lease);
  builtin.discovery_config.leaseDuration_announcementperiod = duration(participant_lease / 3.0);
  if (c.transports != DdsTransports::Builtin) {
    pqos.transport().use_builtin_transports = false;
    if (c.transports == DdsTransports::Udp) {
      auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      if (c.loopback_only) udp->interfaceWhiteList.emplace_back("127.0.0.1");
      pqos.transport().user_transports.push_back(udp);
    } else {
      pqos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
      // Discovery still needs a UDP path; keep it on loopback.
      auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      udp->interfaceWhiteList.emplace_back("127.0.0.1");
      pqos.transport().user_transports.push_back(udp);
    }
  }
  return pqos;
}

// QoS profiles (one place, so the agent and coordinator sides always match). The same settings
// go on writer and reader; only a writer announces its liveliness.
template <class Qos>
Qos stream_qos(Qos q, const DdsConfig& c, bool with_liveliness) {
  q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  if (with_liveliness) {
    q.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = duration(c.lease_s);
    if constexpr (std::is_same_v<Qos, dds::DataWriterQos>) q.liveliness().announcement_period = duration(c.lease_s / 3.0);
    if (c.state_deadline_s > 0.0) q.deadline().period = duration(c.state_deadline_s);
  }
  if (c.transports == DdsTransports::Udp) q.data_sharing().off();  // else unkeyed types bypass UDP
  return q;
}

}  // namespace robosync::transport::fastdds_detail
