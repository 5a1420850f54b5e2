#include "robosync/transport/link_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string_view>

namespace robosync::transport {

namespace {

std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31U);
}

std::uint64_t fnv1a(const std::string& s) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

// Our own uniform draw: std::uniform_real_distribution is implementation-defined, and runs must
// reproduce bit for bit wherever the same seed is used.
double uniform01(std::mt19937_64& rng) noexcept { return static_cast<double>(rng() >> 11U) * 0x1.0p-53; }

}  // namespace

void validate(const LinkImpairment& link, const std::string& where) {
  auto check = [&](double v, const char* name) {
    if (!std::isfinite(v) || v < 0.0) {
      throw std::invalid_argument(where + ": " + name + " must be a finite number >= 0, got " + std::to_string(v));
    }
  };
  check(link.delay_s, "delay");
  check(link.jitter_s, "jitter");
  check(link.loss, "loss");
  if (link.loss > 1.0) {
    throw std::invalid_argument(where + ": loss is a probability in [0, 1], got " + std::to_string(link.loss));
  }
}

std::uint64_t link_seed(std::uint64_t seed, const std::string& from, const std::string& to) noexcept {
  // The same derivation the simulated network always used: existing sim runs reproduce.
  std::uint64_t h = fnv1a(from);
  for (const char c : std::string_view("->")) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  for (const char c : to) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return splitmix64(seed ^ h);
}

LinkModel::LinkModel(std::uint64_t seed, const std::string& from, const std::string& to, const LinkImpairment& impairment)
    : impairment_(impairment), rng_(link_seed(seed, from, to)) {}

void LinkModel::set_impairment(const LinkImpairment& impairment) noexcept {
  impairment_ = impairment;
  if (owed_draws_ > 0 && (impairment_.loss > 0.0 || impairment_.jitter_s > 0.0)) {
    rng_.discard(owed_draws_);
    owed_draws_ = 0;
  }
}

bool LinkModel::schedule(TimeNs now, TimeNs& arrival) noexcept {
  ++stats_.sent;
  if (!(impairment_.loss > 0.0 || impairment_.jitter_s > 0.0)) {
    // Neither draw can change this sample's fate (u < 0 never holds; 0·u = 0): count them instead
    // of making them. A generator is 2.5 KiB of state, a 1,000-arm ring has 3,000 links, and
    // touching them all every step cost more than the draws. The arrival is the drawing path's.
    owed_draws_ += 2;
    arrival = now + from_seconds(impairment_.delay_s + 0.0);
    if (!impairment_.reorder) arrival = std::max(arrival, last_arrival_);
    last_arrival_ = arrival;
    return true;
  }
  // Both draws are made for every sample so that one setting does not shift the other's stream.
  const double u_loss = uniform01(rng_);
  const double u_jitter = uniform01(rng_);
  if (u_loss < impairment_.loss) {
    ++stats_.lost;
    return false;
  }
  arrival = now + from_seconds(impairment_.delay_s + impairment_.jitter_s * u_jitter);
  if (!impairment_.reorder) arrival = std::max(arrival, last_arrival_);
  last_arrival_ = arrival;
  return true;
}

}  // namespace robosync::transport
