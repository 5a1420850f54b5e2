#pragma once

// Swarm time: the one time base of every stamp that leaves a robosync process (a state sample's
// source time, the desired stream, the start instant, statuses, the ROS 2 mirror's header.stamp).
// It is the hosts' synchronized wall clock, CLOCK_REALTIME as chrony or ptp4l keep it (what DDS
// source timestamps and ROS 2 time are), so hosts booted at different times agree on it; each
// host's CLOCK_MONOTONIC counts from its own boot and only times the local loop.

#include <atomic>

#include "robosync/transport/transport.hpp"

namespace robosync::agent {

/// CLOCK_MONOTONIC plus an offset toward CLOCK_REALTIME. now() may be read from any thread; resync()
/// from one at a time. The offset is read at construction and
/// re-read by resync(), which moves it at most `max_slew_ppm` of the monotonic time since the last
/// resync (500 ppm, ntpd's and chrony's default bound on a slew): a wall clock stepped on this host
/// (by hand, or a first NTP correction) makes the swarm time glide toward it, never jump, so a
/// control loop stamped with it stays monotonic. A step is not followed at once: until the slew
/// has caught up, this host's stamps are off by what is left, and the coordinator's clock check
/// reports it (docs/hosts.md).
class SwarmClock final : public transport::Clock {
 public:
  static constexpr double kMaxSlewPpm = 500.0;

  /// `injected_offset_ns` is added to the wall clock (tests of clock errors only: the processes
  /// accept it only with ROBOSYNC_TESTING=1 in their environment).
  explicit SwarmClock(transport::TimeNs injected_offset_ns = 0, double max_slew_ppm = kMaxSlewPpm) noexcept;

  /// Swarm time now [ns since the Unix epoch]. Real-time safe (one clock_gettime).
  [[nodiscard]] transport::TimeNs now() const noexcept override;
  /// The CLOCK_MONOTONIC instant at which this host's swarm time reads `swarm` (for sleeping).
  [[nodiscard]] transport::TimeNs to_monotonic(transport::TimeNs swarm) const noexcept { return swarm - offset(); }
  [[nodiscard]] transport::TimeNs from_monotonic(transport::TimeNs monotonic) const noexcept {
    return monotonic + offset();
  }
  /// Swarm time minus CLOCK_MONOTONIC, as used now.
  [[nodiscard]] transport::TimeNs offset() const noexcept { return offset_.load(std::memory_order_relaxed); }

  /// Re-reads the wall clock and slews toward it; returns what is still to be slewed (the wall
  /// clock minus swarm time) [ns]. Cheap (two clock_gettime): call it at a low rate from the loop.
  transport::TimeNs resync() noexcept;

  /// Changes the injected offset: to resync() that is a step of this host's wall clock (tests).
  void set_injected_offset(transport::TimeNs injected_offset_ns) noexcept { injected_ = injected_offset_ns; }

  /// Offset for a target reading: the wall clock − CLOCK_MONOTONIC now, plus the injection.
  [[nodiscard]] transport::TimeNs target_offset() const noexcept;

 private:
  transport::TimeNs injected_;
  double max_slew_ppm_;
  // Atomic: the DDS backends' threads read now() to stamp the clock exchange (clock_exchange.hpp)
  // while the loop's resync() moves it.
  std::atomic<transport::TimeNs> offset_;
  transport::TimeNs last_resync_;  // CLOCK_MONOTONIC
};

}  // namespace robosync::agent
