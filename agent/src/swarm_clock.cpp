#include "robosync/agent/swarm_clock.hpp"

#include <cmath>

#include "robosync/agent/realtime.hpp"

namespace robosync::agent {

SwarmClock::SwarmClock(transport::TimeNs injected_offset_ns, double max_slew_ppm) noexcept
    : injected_(injected_offset_ns), max_slew_ppm_(max_slew_ppm), offset_(0), last_resync_(steady_now()) {
  offset_.store(target_offset(), std::memory_order_relaxed);
}

transport::TimeNs SwarmClock::now() const noexcept { return steady_now() + offset(); }

transport::TimeNs SwarmClock::target_offset() const noexcept {
  // Read the wall clock between two monotonic readings and take their middle: the pair is then
  // off by at most half the (sub-microsecond) time the three reads take.
  const transport::TimeNs m0 = steady_now();
  const transport::TimeNs r = wall_now();
  const transport::TimeNs m1 = steady_now();
  return r - (m0 + (m1 - m0) / 2) + injected_;
}

transport::TimeNs SwarmClock::resync() noexcept {
  const transport::TimeNs mono = steady_now();
  const transport::TimeNs target = target_offset();
  const double allowed = max_slew_ppm_ * 1e-6 * static_cast<double>(mono - last_resync_);
  last_resync_ = mono;
  const transport::TimeNs current = offset();
  const transport::TimeNs diff = target - current;
  const transport::TimeNs next = std::abs(static_cast<double>(diff)) <= allowed
                                     ? target
                                     : current + (diff > 0 ? static_cast<transport::TimeNs>(allowed)
                                                           : -static_cast<transport::TimeNs>(allowed));
  offset_.store(next, std::memory_order_relaxed);
  return target - next;
}

}  // namespace robosync::agent
