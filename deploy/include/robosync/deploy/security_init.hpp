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
  /// Validity of the identities and permissions (UTC seconds since the epoch); 0: a minute ago
  /// (clock skew), and `valid_for_s` from now.
  std::int64_t not_before = 0;
  std::int64_t not_after = 0;
  std::int64_t valid_for_s = 365LL * 86400;
};

/// What init or renew did, for its report.
struct SecurityInitResult {
  bool new_ca = false;  ///< false: the CA already in `dir`/ca was reused
  std::vector<std::string> participants;
  std::int64_t not_before = 0;  ///< the validity given to them (UTC seconds)
  std::int64_t not_after = 0;
};

/// Writes the credentials of every participant of `spec` under `dir`: a CA (created once in
/// dir/ca, reused afterwards so identities can be re-issued), then per participant an EC P-256
/// key and a certificate signed by the CA, its permissions signed (S/MIME) by the CA, and copies
/// of the CA certificate and of the signed governance. Throws std::runtime_error on failure.
SecurityInitResult security_init(const swarm::SwarmSpec& spec, const std::filesystem::path& dir, const SecurityInitOptions& o);

/// `robosync security renew`: a new key, certificate and signed permissions, with the validity of
/// `o`, for each participant in `only` (every participant when empty), signed by the CA already
/// in `dir`/ca; the others' files are left as they are, so a robot that is not renewed is cut off
/// when its identity expires (docs/security.md, "Revocation"). `o.protection` is unused: the
/// governance keeps its rules and signature. Throws std::runtime_error without a CA or
/// governance in `dir`, std::invalid_argument for an id that is no participant of `spec`.
SecurityInitResult security_renew(const swarm::SwarmSpec& spec, const std::filesystem::path& dir,
                                  const std::vector<std::string>& only, const SecurityInitOptions& o);

using transport::format_utc;
using transport::parse_utc;

}  // namespace robosync::deploy
