#pragma once

// The Fast DDS participant every robosync endpoint creates (the swarm's backend and the ROS 2
// endpoints alike): one place for the discovery lease and the transports (docs/dds.md).
// Internal to transport/fastdds/src.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "robosync/transport/dds.hpp"

namespace robosync::transport::fastdds_detail {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

inline Duration_t duration(double s) {
  const auto sec = static_cast<std::int32_t>(std::floor(s));
  return {sec, static_cast<std::uint32_t>(std::llround((s - sec) * 1e9))};
}

/// Owns a participant and deletes everything it created, in order.
class Participant {
 public:
  Participant(const DdsConfig& c, const std::string& name) {
    validate(c);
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
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
        static_cast<dds::DomainId_t>(c.domain_id), pqos, nullptr, dds::StatusMask::none());
    if (participant_ == nullptr) {
      throw std::runtime_error("Fast DDS refused to create a participant on domain " + std::to_string(c.domain_id));
    }
    dds::PublisherQos pub = dds::PUBLISHER_QOS_DEFAULT;
    dds::SubscriberQos sub = dds::SUBSCRIBER_QOS_DEFAULT;
    if (!c.partition.empty()) {
      pub.partition().push_back(c.partition.c_str());
      sub.partition().push_back(c.partition.c_str());
    }
    publisher_ = participant_->create_publisher(pub);
    subscriber_ = participant_->create_subscriber(sub);
    if (publisher_ == nullptr || subscriber_ == nullptr) throw std::runtime_error("Fast DDS refused a publisher or subscriber");
  }

  ~Participant() {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  template <class PubSubType>
  dds::Topic* topic(const char* name) {
    dds::TypeSupport type(new PubSubType());
    type.register_type(participant_);
    dds::Topic* t = participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw std::runtime_error(std::string("Fast DDS refused topic ") + name);
    return t;
  }

  dds::DataWriter* writer(dds::Topic* t, const dds::DataWriterQos& q) {
    dds::DataWriter* w = publisher_->create_datawriter(t, q);
    if (w == nullptr) throw std::runtime_error("Fast DDS refused a writer on " + t->get_name());
    return w;
  }

  dds::DataReader* reader(dds::Topic* t, const dds::DataReaderQos& q, dds::DataReaderListener* l) {
    dds::DataReader* r = subscriber_->create_datareader(t, q, l, dds::StatusMask::all());
    if (r == nullptr) throw std::runtime_error("Fast DDS refused a reader on " + t->get_name());
    return r;
  }

 private:
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
};

}  // namespace robosync::transport::fastdds_detail
