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

#include "robosync/cli/swarm_spec.hpp"
#include "robosync/transport/dds.hpp"

namespace robosync::cli {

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

/// What `robosync security init` is asked for.
struct SecurityInitOptions {
  SecurityProtection protection = SecurityProtection::Data;
  /// Validity of the identities and permissions (UTC seconds since the epoch); 0: now, and now + 365 days.
  std::int64_t not_before = 0;
  std::int64_t not_after = 0;
};

/// What init did, for its report.
struct SecurityInitResult {
  bool new_ca = false;  ///< false: the CA already in `dir`/ca was reused
  std::vector<std::string> participants;
};

/// Writes the credentials of every participant of `spec` under `dir`: a CA (created once in
/// dir/ca, reused afterwards so identities can be re-issued), then per participant an EC P-256
/// key and a certificate signed by the CA, its permissions signed (S/MIME) by the CA, and copies
/// of the CA certificate and of the signed governance. Throws std::runtime_error on failure.
SecurityInitResult security_init(const SwarmSpec& spec, const std::filesystem::path& dir, const SecurityInitOptions& o);

/// "YYYY-MM-DD" or "YYYY-MM-DDThh:mm:ss" (UTC) as seconds since the epoch; nullopt when malformed.
[[nodiscard]] std::optional<std::int64_t> parse_utc(const std::string& text);
/// Seconds since the epoch as "YYYY-MM-DDThh:mm:ss" (UTC), the permissions' format.
[[nodiscard]] std::string format_utc(std::int64_t t);

}  // namespace robosync::cli
