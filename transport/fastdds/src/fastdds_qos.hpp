#pragma once

// The Fast DDS backend's participant and state-stream QoS, in one place: the backend and the raw
// vendor ping-pong of `robosync latency` (cli/src/latency/) build their entities from these, so
// "the same QoS" is true by construction. Internal: includes Fast DDS headers.

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <arpa/inet.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/common/Locator.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <netdb.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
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

/// Robots (instances of the keyed state and status topics) one reader keeps apart.
inline constexpr std::int32_t kMaxSwarmSize = 1024;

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

/// The DDS Security builtin plugins with `s`'s credentials (Fast DDS wants file:// URIs).
inline void configure_security(dds::DomainParticipantQos& pqos, const DdsSecurity& s) {
  auto& props = pqos.properties().properties();
  const auto set = [&](const std::string& name, const std::string& value) { props.emplace_back(name, value); };
  const auto uri = [](const std::string& path) { return "file://" + path; };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(s.identity_ca));
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(s.certificate));
  set("dds.sec.auth.builtin.PKI-DH.private_key", uri(s.private_key));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(s.permissions_ca));
  set("dds.sec.access.builtin.Access-Permissions.governance", uri(s.governance));
  set("dds.sec.access.builtin.Access-Permissions.permissions", uri(s.permissions));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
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

/// The participant of every robosync process: discovery lease, discovery mode and the transports
/// of `c`, on top of the user's XML profile defaults.
inline dds::DomainParticipantQos participant_qos(const DdsConfig& c, const std::string& name) {
  // Start from the defaults of the user's XML profiles (FASTRTPS_DEFAULT_PROFILES_FILE or
  // ./DEFAULT_FASTRTPS_PROFILES.xml), not from the built-in constants: what robosync sets below
  // goes on top, everything else in the profile takes effect.
  auto* factory = dds::DomainParticipantFactory::get_instance();
  factory->load_profiles();
  dds::DomainParticipantQos pqos;
  factory->get_default_participant_qos(pqos);
  pqos.name(name);
  if (!c.participant_user_data.empty()) {
    pqos.user_data().setValue(std::vector<eprosima::fastrtps::rtps::octet>(c.participant_user_data.begin(), c.participant_user_data.end()));
  }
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
    // Non-blocking sends: a datagram that does not fit the socket's buffer is dropped, not
    // waited for. While a peer's host is cut off, Linux queues the datagrams for it awaiting an
    // ARP answer (about 3 s) and charges them to the socket: a blocking sendto then held a Fast
    // DDS lock the control thread waits on, and the loop froze for the partition's length
    // (found by scripts/soak.sh, docs/hardening.md "A long soak"). A state is stale a period
    // later anyway; reliable topics resend what was dropped.
    auto udp_descriptor = [] {
      auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      udp->non_blocking_send = true;
      return udp;
    };
    if (c.transports == DdsTransports::Udp) {
      auto udp = udp_descriptor();
      if (c.loopback_only) udp->interfaceWhiteList.emplace_back("127.0.0.1");
      pqos.transport().user_transports.push_back(udp);
    } else {
      pqos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
      // Discovery still needs a UDP path; keep it on loopback.
      auto udp = udp_descriptor();
      udp->interfaceWhiteList.emplace_back("127.0.0.1");
      pqos.transport().user_transports.push_back(udp);
    }
  }
  configure_discovery(pqos, c);
  if (c.security.enabled()) configure_security(pqos, c.security);
  return pqos;
}

// QoS profiles (one place, so the agent and coordinator sides always match): every stream is
// best effort, volatile, keep last 1 per instance, on writer and reader alike, and asks for no
// liveliness and no deadline. Fast DDS 2.9.1 re-arms a timer of the participant's event thread,
// and so wakes that thread, for each of them on every sample: the writer's manual liveliness
// and deadline on every write, the reader's liveliness lease and deadline on every sample
// received (about two wake-ups per sample each way, measured: docs/scale.md, "Wake-ups"). The
// agent learns the same from the samples' arrival times instead (PeerSlots: a peer silent for a
// lease goes down, a deadline miss per deadline period without a sample), and a process that
// dies leaves with its participant's lease.
template <class Qos>
Qos stream_qos(Qos q, const DdsConfig& c) {
  q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  // One instance per robot on the keyed topics: Fast DDS's default max_instances is 10, which
  // silently capped a swarm at 10 robots (a reader took 10 instances, its own included, and
  // ignored the rest; found by bench/discovery_time.py at N = 16). Bounded, not LENGTH_UNLIMITED:
  // with unlimited limits Fast DDS 2.9.1 wrote nothing at all.
  q.resource_limits().max_instances = kMaxSwarmSize;
  q.resource_limits().max_samples_per_instance = 1;
  q.resource_limits().max_samples = kMaxSwarmSize;
  if (c.transports == DdsTransports::Udp) q.data_sharing().off();  // else unkeyed types bypass UDP
  return q;
}

}  // namespace robosync::transport::fastdds_detail
