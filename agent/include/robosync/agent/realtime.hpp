#pragma once

// What a real-time control loop needs from the operating system, in one place.

#include <string>
#include <vector>

#include "robosync/transport/transport.hpp"

namespace robosync::agent {

/// CLOCK_MONOTONIC [ns]: the local loop's clock (every process and container of a host shares it).
[[nodiscard]] transport::TimeNs steady_now() noexcept;
/// CLOCK_REALTIME [ns since the Unix epoch]: the wall clock swarm time follows (swarm_clock.hpp).
[[nodiscard]] transport::TimeNs wall_now() noexcept;

/// Sleeps until the absolute instant `t` on CLOCK_MONOTONIC (resumes after signals unless
/// `interrupted` turns true).
void sleep_until(transport::TimeNs t, const volatile bool* interrupted = nullptr) noexcept;

struct RealtimeRequest {
  int fifo_priority = 0;  ///< 1..99: SCHED_FIFO; 0: leave the scheduler alone
  bool lock_memory = false;
  int cpu = -1;           ///< pin the calling thread; -1: leave it
  /// The calling thread's timer slack (prctl PR_SET_TIMERSLACK): Linux lets a normal thread's
  /// clock_nanosleep end up to 50 us late by default, on every step (SCHED_FIFO threads have
  /// none). 0: leave the default.
  long timer_slack_ns = 1;
};

/// The calling thread's timer slack in ns (prctl PR_GET_TIMERSLACK); -1 when it cannot be read.
[[nodiscard]] long timer_slack_ns() noexcept;

/// Applies what it can of `request` to the calling thread and process. Returns one line per
/// thing the system refused, saying what and why (EPERM: needs CAP_SYS_NICE / RLIMIT_RTPRIO ...);
/// empty when all of it took effect.
[[nodiscard]] std::vector<std::string> apply_realtime(const RealtimeRequest& request);

}  // namespace robosync::agent
