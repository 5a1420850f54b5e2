#pragma once

// What every DDS backend shares: its configuration, the agent endpoint type, the choice of
// middleware at run time. No vendor header leaks through here: the wire types (idl/robosync.idl,
// generated at build time by fastddsgen or idlc) and the vendor APIs stay inside each backend.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "robosync/transport/transport.hpp"

namespace robosync::transport {

enum class DdsTransports {
  Udp,      ///< UDPv4 only, data-sharing off: works between processes, containers and hosts
  Shm,      ///< shared memory only: one host, lowest latency (Fast DDS; Cyclone uses UDP)
  Builtin,  ///< the vendor's defaults (Fast DDS: UDPv4 + shared memory)
};

/// How participants find each other (docs/dds.md, "Discovery").
enum class DiscoveryMode {
  Multicast,  ///< the vendors' default SPDP (Cyclone on loopback: unicast to 127.0.0.1)
  Server,     ///< Fast DDS Discovery Server: every participant is a client of `servers`
  Peers,      ///< no multicast at all: unicast SPDP to the `peers` addresses
};

/// A Fast DDS Discovery Server (the `fast-discovery-server` tool of fastdds-tools).
struct DiscoveryServer {
  std::string address = "127.0.0.1";  ///< IPv4 address or host name
  int port = 11811;
  int id = 0;  ///< the server id (`fast-discovery-server -i`): it fixes the server's GUID prefix
};

struct DdsDiscovery {
  DiscoveryMode mode = DiscoveryMode::Multicast;
  std::vector<DiscoveryServer> servers;  ///< mode Server
  std::vector<std::string> peers;        ///< mode Peers: IPv4 addresses or host names
  /// Mode Peers: the participant indices whose well-known ports are probed at each peer (both
  /// vendors number participants on a host from 0; Cyclone's MaxAutoParticipantIndex).
  int max_participant_index = 63;
};

/// DDS Security with the OMG builtin plugins (PKI-DH authentication, Access-Permissions, AES-GCM-GMAC)
/// and ONE participant's credentials: absolute paths of PEM files and of the S/MIME-signed
/// governance and permissions documents (`robosync security init`, docs/security.md).
struct DdsSecurity {
  std::string identity_ca;     ///< CA certificate that signs every identity of the swarm
  std::string certificate;     ///< this participant's identity certificate
  std::string private_key;     ///< its private key (unencrypted PEM)
  std::string permissions_ca;  ///< CA certificate that signs governance and permissions
  std::string governance;      ///< signed governance document (.p7s)
  std::string permissions;     ///< signed permissions document of this participant (.p7s)
  /// How long from the check on the identity and the permissions must stay valid (a run's start
  /// delay and duration): the builtin plugins read no CRLs, so identities are short-lived and
  /// renewed (docs/security.md), and one that would expire mid-run is refused at the start.
  double must_stay_valid_s = 0.0;
  [[nodiscard]] bool enabled() const noexcept { return !certificate.empty(); }
};

/// Checks `s` before a vendor sees it (the vendors only log "initialization error"): every file
/// readable, the key matches the certificate, the certificate chains to the identity CA and is
/// within its validity, governance and permissions carry a valid signature of the permissions CA,
/// the permissions name the certificate's subject, and neither expires within
/// `s.must_stay_valid_s`. Throws std::runtime_error naming the file and the reason.
void check_security(const DdsSecurity& s);

/// The end of the validity of a permissions document's grant to `subject` (its
/// <validity><not_after>, UTC seconds since the epoch); nullopt when the document has no such
/// grant or the date is malformed.
[[nodiscard]] std::optional<std::int64_t> permissions_not_after(std::string_view permissions_xml, std::string_view subject);

/// "YYYY-MM-DD" or "YYYY-MM-DDThh:mm:ss" (UTC) as seconds since the epoch; nullopt when malformed.
[[nodiscard]] std::optional<std::int64_t> parse_utc(std::string_view text);
/// Seconds since the epoch as "YYYY-MM-DDThh:mm:ss" (UTC), the permissions' format.
[[nodiscard]] std::string format_utc(std::int64_t t);

/// The partition of robot `robot`'s state and status writers when DdsConfig::robot_partitions is
/// on: "<partition>.<robot>".
[[nodiscard]] std::string robot_partition(std::string_view partition, std::string_view robot);
/// robot_partition() of each of `robots`, in order: what a reader of those robots subscribes to.
[[nodiscard]] std::vector<std::string> robot_partitions(std::string_view partition, const std::vector<std::string>& robots);

struct DdsConfig {
  int domain_id = 0;
  std::string partition;  ///< the swarm name: swarms in one domain do not see each other
  double lease_s = 0.5;   ///< liveliness lease of the state writers and of the participant
  double state_deadline_s = 0.0;  ///< deadline QoS of the state topic (0: none)
  DdsTransports transports = DdsTransports::Udp;
  /// Keep all traffic (discovery included) on 127.0.0.1. Off for swarms across hosts.
  bool loopback_only = true;
  DdsDiscovery discovery;
  /// Empty (not enabled): an unsecured participant.
  DdsSecurity security;
  /// Each robot's state and status writers in a partition of their own, robot_partition(), and
  /// each agent's state reader in its peers' partitions only: a writer then sends to the agents
  /// coupled to it and to no other (the swarm file's dds.state_layout per_robot, the default).
  /// DDS permissions are granted per topic and partition, so this is also what lets a secured
  /// robot publish only its own state; with security every peer gets a reader of its own, to know
  /// whose partition a sample came by. Off: every robot in the one partition (state_layout shared).
  bool robot_partitions = false;
  /// The swarm's robot ids: the coordinator's status reader subscribes to their partitions when
  /// robot_partitions is on.
  std::vector<std::string> robots;
  /// The participant's USER_DATA QoS (empty: none); a ROS 2 participant's says its enclave.
  std::string participant_user_data;
};

/// Throws std::invalid_argument naming the field when a value is out of range.
void validate(const DdsConfig& config);

/// One reader of robots' own streams (state for an agent, status and clock answers for the
/// coordinator), as a backend creates it: the partitions its subscriber lists (empty: the
/// participant's own subscriber, the swarm's partition) and the one robot its partition binds it
/// to (empty: none).
struct RobotStreamReader {
  std::string robot;
  std::vector<std::string> partitions;
};
/// The readers of `robots`' streams under `c`: the layout both vendors must put on the wire alike
/// (docs/dds.md). Shared layout: one reader in the swarm's partition. Per-robot partitions: one
/// reader over the robots' partitions (none for no robots); with DDS Security one per robot,
/// bound to it, so a sample's partition says whose it is.
[[nodiscard]] std::vector<RobotStreamReader> robot_stream_readers(const DdsConfig& c, const std::vector<std::string>& robots);

/// "multicast", "server" or "peers"; nullopt for anything else.
[[nodiscard]] std::optional<DiscoveryMode> parse_discovery_mode(std::string_view name) noexcept;
[[nodiscard]] const char* to_string(DiscoveryMode m) noexcept;

/// An agent's view of the swarm: its state stream and its peers' (Transport) and the run
/// protocol (AgentChannel), on one DDS participant.
class AgentEndpoint : public Transport, public AgentChannel {
 public:
  /// Samples refused before any slot: they named a robot that is not a peer.
  [[nodiscard]] virtual std::uint64_t dropped_unknown_robot() const noexcept = 0;
  /// Samples refused because they named another robot than the one whose partition they came
  /// by (DdsConfig::robot_partitions; under DDS Security only that robot may write there).
  [[nodiscard]] virtual std::uint64_t dropped_impersonating() const noexcept { return 0; }
};

/// The DDS implementation an endpoint runs on. Both speak standard RTPS with the same types and
/// QoS, so one swarm may mix them (docs/dds.md, "Cyclone DDS").
enum class Middleware { FastDds, CycloneDds };

/// "fastdds" or "cyclonedds"; nullopt for anything else.
[[nodiscard]] std::optional<Middleware> parse_middleware(std::string_view name) noexcept;
[[nodiscard]] const char* to_string(Middleware m) noexcept;

// The factories that create endpoints on a backend are in robosync/transport/dds_factory.hpp
// (library robosync_transport_dds): this interface names no vendor.
}  // namespace robosync::transport
