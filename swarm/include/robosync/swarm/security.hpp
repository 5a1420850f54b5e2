#pragma once

// DDS Security for a swarm (docs/security.md): where `robosync security init` puts each
// participant's credentials, and the governance and permissions documents it signs. One
// directory per participant, in the file names of a ROS 2 (SROS2) enclave, so each can be copied
// to its host alone; the CA's private key stays in ca/.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/transport/dds.hpp"

namespace robosync::swarm {

/// The participant names that are not robots: the coordinator and an identity for ROS 2 tools.
inline constexpr const char* kCoordinatorParticipant = "coordinator";
inline constexpr const char* kRos2Participant = "ros2";

/// The largest domain id a secured swarm runs on: the documents cover 0-230, as far as Cyclone's
/// access-control parser accepts.
inline constexpr int kMaxSecuredDomain = 230;

/// What the governance protects on the wire.
enum class SecurityProtection {
  Data,  ///< payloads encrypted (AES-GCM), discovery and liveliness encrypted; RTPS headers clear
  All,   ///< every submessage encrypted and every RTPS message signed too
};

/// Every participant of `spec` that gets an identity: each robot, the coordinator, ros2.
[[nodiscard]] std::vector<std::string> security_participants(const SwarmSpec& spec);

/// The certificate subject of `participant` in RFC 2253 order (as the permissions name it) and in
/// the form `openssl req -subj` takes.
[[nodiscard]] std::string security_subject(const SwarmSpec& spec, const std::string& participant);
[[nodiscard]] std::string security_subject_openssl(const SwarmSpec& spec, const std::string& participant);

/// The credentials of `participant` under `dir` (absolute paths).
[[nodiscard]] transport::DdsSecurity security_files(const std::filesystem::path& dir, const std::string& participant);
/// The credentials of `participant` of secured swarm `spec`, which must stay valid for a run of
/// it (start delay and duration).
[[nodiscard]] transport::DdsSecurity security_files(const SwarmSpec& spec, const std::string& participant);
/// The CA's certificate and key under `dir`.
[[nodiscard]] std::filesystem::path security_ca_certificate(const std::filesystem::path& dir);
[[nodiscard]] std::filesystem::path security_ca_key(const std::filesystem::path& dir);

/// The governance document: every domain, no unauthenticated participant, access control on
/// every topic, `protection` on the wire.
[[nodiscard]] std::string governance_xml(SecurityProtection protection);

/// The permissions of `participant` (DDS Security 1.1, default DENY), valid from `not_before` to
/// `not_after` (YYYY-MM-DDThh:mm:ss, UTC): a robot publishes state and status only in its own
/// partition and its ROS 2 mirror; the coordinator publishes the desired stream and the
/// commands; ros2 reads the mirrors and writes the desired trajectory.
[[nodiscard]] std::string permissions_xml(const SwarmSpec& spec, const std::string& participant,
                                          const std::string& not_before, const std::string& not_after);

}  // namespace robosync::swarm
