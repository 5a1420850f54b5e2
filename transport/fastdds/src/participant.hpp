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
#include <arpa/inet.h>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/common/Locator.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <netdb.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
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

/// The IPv4 address of `host` (a dotted quad or a name: containers find each other by name).
inline std::string resolve_ipv4(const std::string& host) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), nullptr, &hints, &found);
  if (rc != 0 || found == nullptr) {
    throw std::runtime_error("dds discovery: cannot resolve '" + host + "': " + ::gai_strerror(rc));
  }
  char text[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(found->ai_addr)->sin_addr, text, sizeof text);
  ::freeaddrinfo(found);
  return text;
}

inline eprosima::fastrtps::rtps::Locator_t udp_locator(const std::string& address, std::uint32_t port) {
  eprosima::fastrtps::rtps::Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(l, address);
  l.port = port;
  return l;
}

/// RTPS well-known metatraffic unicast port of participant `index` in `domain` (PB 7400, DG 250,
/// PG 2, d1 10): the port a peer's SPDP is sent to when no multicast is used.
inline std::uint32_t metatraffic_unicast_port(int domain, int index) {
  return static_cast<std::uint32_t>(7400 + 250 * domain + 10 + 2 * index);
}

inline void configure_discovery(dds::DomainParticipantQos& pqos, const DdsConfig& c) {
  auto& builtin = pqos.wire_protocol().builtin;
  const auto& d = c.discovery;
  if (d.mode == DiscoveryMode::Server) {
    builtin.discovery_config.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
    for (const auto& s : d.servers) {
      eprosima::fastdds::rtps::RemoteServerAttributes server;
      if (!eprosima::fastdds::rtps::get_server_client_default_guidPrefix(s.id, server.guidPrefix)) {
        throw std::runtime_error("dds discovery: no GUID prefix for server id " + std::to_string(s.id));
      }
      server.metatrafficUnicastLocatorList.push_back(udp_locator(resolve_ipv4(s.address), static_cast<std::uint32_t>(s.port)));
      builtin.discovery_config.m_DiscoveryServers.push_back(server);
    }
    // Clients ping the server every sync period until it answers: the default 450 ms would be
    // most of a small swarm's discovery time (docs/dds.md, "Discovery": measured).
    builtin.discovery_config.discoveryServer_client_syncperiod = duration(0.1);
  } else if (d.mode == DiscoveryMode::Peers) {
    // An explicit metatraffic unicast locator (port 0: the participant's well-known port) and no
    // multicast one: Fast DDS then neither listens to nor sends discovery multicast.
    builtin.metatrafficMulticastLocatorList.clear();
    builtin.metatrafficUnicastLocatorList.clear();
    eprosima::fastrtps::rtps::Locator_t own;
    own.kind = LOCATOR_KIND_UDPv4;
    if (c.loopback_only) eprosima::fastrtps::rtps::IPLocator::setIPv4(own, "127.0.0.1");
    builtin.metatrafficUnicastLocatorList.push_back(own);
    for (const auto& peer : d.peers) {
      const std::string ip = resolve_ipv4(peer);
      for (int i = 0; i <= d.max_participant_index; ++i) {
        builtin.initialPeersList.push_back(udp_locator(ip, metatraffic_unicast_port(c.domain_id, i)));
      }
    }
  }
}

/// Owns a participant and deletes everything it created, in order.
class Participant {
 public:
  Participant(const DdsConfig& c, const std::string& name) {
    validate(c);
    // Start from the defaults of the user's XML profiles (FASTRTPS_DEFAULT_PROFILES_FILE or
    // ./DEFAULT_FASTRTPS_PROFILES.xml), not from the built-in constants: what robosync sets below
    // goes on top, everything else in the profile takes effect.
    auto* factory = dds::DomainParticipantFactory::get_instance();
    factory->load_profiles();
    dds::DomainParticipantQos pqos;
    factory->get_default_participant_qos(pqos);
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
    configure_discovery(pqos, c);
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

  /// The publisher's and subscriber's defaults: the XML profile's when there is one.
  [[nodiscard]] dds::DataWriterQos default_writer_qos() const { return publisher_->get_default_datawriter_qos(); }
  [[nodiscard]] dds::DataReaderQos default_reader_qos() const { return subscriber_->get_default_datareader_qos(); }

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
