#include "robosync/agent/swarm_clock.hpp"

#include <time.h>

#include <cmath>

namespace robosync::agent {

namespace {

transport::TimeNs read(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<transport::TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

SwarmClock::SwarmClock(transport::TimeNs injected_offset_ns, double max_slew_ppm) noexcept
    : injected_(injected_offset_ns), max_slew_ppm_(max_slew_ppm), offset_(0), last_resync_(read(CLOCK_MONOTONIC)) {
  offset_ = target_offset();
}

transport::TimeNs SwarmClock::now() const noexcept { return read(CLOCK_MONOTONIC) + offset_; }

transport::TimeNs SwarmClock::target_offset() const noexcept {
  // Read the wall clock between two monotonic readings and take their middle: the pair is then
  // off by at most half the (sub-microsecond) time the three reads take.
  const transport::TimeNs m0 = read(CLOCK_MONOTONIC);
  const transport::TimeNs r = read(CLOCK_REALTIME);
  const transport::TimeNs m1 = read(CLOCK_MONOTONIC);
  return r - (m0 + (m1 - m0) / 2) + injected_;
}

transport::TimeNs SwarmClock::resync() noexcept {
  const transport::TimeNs mono = read(CLOCK_MONOTONIC);
  const transport::TimeNs target = target_offset();
  const double allowed = max_slew_ppm_ * 1e-6 * static_cast<double>(mono - last_resync_);
  last_resync_ = mono;
  const transport::TimeNs diff = target - offset_;
  if (std::abs(static_cast<double>(diff)) <= allowed) {
    offset_ = target;
  } else {
    offset_ += diff > 0 ? static_cast<transport::TimeNs>(allowed) : -static_cast<transport::TimeNs>(allowed);
  }
  return target - offset_;
}

}  // namespace robosync::agent
