#pragma once

// The common frame of robosync's long-running executables: SIGINT/SIGTERM set a stop flag the
// loops poll (so every file is written on the way out), and every error ends in one clear line
// with an exit status (2: a refused swarm file, 1: anything else).

#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::swarm {

/// Set by SIGINT/SIGTERM once install_stop_signals() ran.
inline volatile bool g_stop_requested = false;

inline void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_stop_requested = true; };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

/// The wall-clock offset a test injects into a process's swarm time (`--inject-clock-offset S`),
/// in ns. Refused unless the environment has ROBOSYNC_TESTING=1, so that no production command
/// line can shift a robot's clock by accident; a warning says so when it is set.
inline transport::TimeNs injected_clock_offset(double seconds, const std::string& who) {
  if (seconds == 0.0) return 0;
  const char* testing = std::getenv("ROBOSYNC_TESTING");
  if (testing == nullptr || std::string(testing) != "1") {
    throw std::invalid_argument(who + ": --inject-clock-offset is for tests of clock errors only (set ROBOSYNC_TESTING=1)");
  }
  if (!std::isfinite(seconds) || std::abs(seconds) > 1e6) {
    throw std::invalid_argument(who + ": --inject-clock-offset must be finite and within 1e6 s");
  }
  spdlog::warn("{}: TESTING: this process's swarm time is its wall clock {:+.6f} s", who, seconds);
  return static_cast<transport::TimeNs>(std::llround(seconds * 1e9));
}

/// Logs (progress, warnings, errors) go to stderr; stdout is left for results.
inline void log_to_stderr(const std::string& name) { spdlog::set_default_logger(spdlog::stderr_color_mt(name)); }

template <class Run>
int guarded_main(const std::string& who, Run&& run) {
  log_to_stderr(who);
  install_stop_signals();
  try {
    return run();
  } catch (const SwarmFileError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", who, e.what());
    return 1;
  }
}

}  // namespace robosync::swarm
