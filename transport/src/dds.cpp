#include <cmath>
#include <stdexcept>

#include "robosync/transport/dds.hpp"

namespace robosync::transport {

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
}

std::optional<Middleware> parse_middleware(std::string_view name) noexcept {
  if (name == "fastdds") return Middleware::FastDds;
  if (name == "cyclonedds") return Middleware::CycloneDds;
  return std::nullopt;
}

const char* to_string(Middleware m) noexcept { return m == Middleware::FastDds ? "fastdds" : "cyclonedds"; }

}  // namespace robosync::transport
