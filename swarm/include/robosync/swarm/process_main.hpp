#pragma once

// The common frame of robosync's long-running executables: SIGINT/SIGTERM set a stop flag the
// loops poll (so every file is written on the way out), and every error ends in one clear line
// with an exit status (2: a refused swarm file, 1: anything else).

#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <exception>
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
