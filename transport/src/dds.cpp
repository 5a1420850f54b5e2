#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

#include "robosync/transport/dds.hpp"

namespace robosync::transport {

namespace {
/// Host names and IPv4 addresses only: they end up in vendor XML and locators.
bool plausible_host(const std::string& h) {
  return !h.empty() && h.size() <= 253 && std::all_of(h.begin(), h.end(), [](unsigned char ch) {
    return std::isalnum(ch) != 0 || ch == '.' || ch == '-' || ch == '_';
  });
}
}  // namespace

void validate(const DdsConfig& c) {
  if (c.domain_id < 0 || c.domain_id > 232) {
    throw std::invalid_argument("dds domain " + std::to_string(c.domain_id) + " is out of range [0, 232]");
  }
  if (!std::isfinite(c.lease_s) || c.lease_s <= 0.0) {
    throw std::invalid_argument("dds lease must be > 0 s, got " + std::to_string(c.lease_s));
  }
  if (!std::isfinite(c.state_deadline_s) || c.state_deadline_s < 0.0) {
    throw std::invalid_argument("dds state deadline must be >= 0 s, got " + std::to_string(c.state_deadline_s));
  }
  const auto& d = c.discovery;
  if (d.mode == DiscoveryMode::Server && d.servers.empty()) {
    throw std::invalid_argument("dds discovery mode server needs at least one server");
  }
  if (d.mode == DiscoveryMode::Peers && d.peers.empty()) {
    throw std::invalid_argument("dds discovery mode peers needs at least one peer address");
  }
  for (const auto& s : d.servers) {
    if (!plausible_host(s.address)) throw std::invalid_argument("dds discovery server address '" + s.address + "' is not a host name or IPv4 address");
    if (s.port < 1 || s.port > 65535) throw std::invalid_argument("dds discovery server port " + std::to_string(s.port) + " is out of range [1, 65535]");
    if (s.id < 0 || s.id > 255) throw std::invalid_argument("dds discovery server id " + std::to_string(s.id) + " is out of range [0, 255]");
  }
  for (const auto& p : d.peers) {
    if (!plausible_host(p)) throw std::invalid_argument("dds discovery peer '" + p + "' is not a host name or IPv4 address");
  }
  if (d.max_participant_index < 0 || d.max_participant_index > 119) {
    // 119: the last index whose well-known ports stay below the next domain's (250 per domain).
    throw std::invalid_argument("dds discovery max_participant_index " + std::to_string(d.max_participant_index) +
                                " is out of range [0, 119]");
  }
}

std::optional<DiscoveryMode> parse_discovery_mode(std::string_view name) noexcept {
  if (name == "multicast") return DiscoveryMode::Multicast;
  if (name == "server") return DiscoveryMode::Server;
  if (name == "peers") return DiscoveryMode::Peers;
  return std::nullopt;
}

const char* to_string(DiscoveryMode m) noexcept {
  switch (m) {
    case DiscoveryMode::Server: return "server";
    case DiscoveryMode::Peers: return "peers";
    case DiscoveryMode::Multicast: break;
  }
  return "multicast";
}

std::optional<Middleware> parse_middleware(std::string_view name) noexcept {
  if (name == "fastdds") return Middleware::FastDds;
  if (name == "cyclonedds") return Middleware::CycloneDds;
  return std::nullopt;
}

const char* to_string(Middleware m) noexcept { return m == Middleware::FastDds ? "fastdds" : "cyclonedds"; }

}  // namespace robosync::transport
