#pragma once

// `robosync security init` (docs/security.md): the keys, certificates and signed documents of a
// swarm's participants, made with libcrypto, in the layout robosync/swarm/security.hpp names.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "robosync/swarm/security.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::deploy {

using swarm::SecurityProtection;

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
SecurityInitResult security_init(const swarm::SwarmSpec& spec, const std::filesystem::path& dir, const SecurityInitOptions& o);

/// "YYYY-MM-DD" or "YYYY-MM-DDThh:mm:ss" (UTC) as seconds since the epoch; nullopt when malformed.
[[nodiscard]] std::optional<std::int64_t> parse_utc(const std::string& text);
/// Seconds since the epoch as "YYYY-MM-DDThh:mm:ss" (UTC), the permissions' format.
[[nodiscard]] std::string format_utc(std::int64_t t);

}  // namespace robosync::deploy
