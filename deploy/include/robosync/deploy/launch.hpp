#pragma once

// `robosync launch`: a swarm's coordinator and agents as processes on this host, supervised
// (docs/dds.md).

#include <optional>
#include <string>

namespace robosync::deploy {

struct LaunchOptions {
  std::string file;  ///< the swarm file
  std::string out;   ///< the run's folder
  std::optional<int> domain;
  std::optional<std::string> middleware;  ///< every process on this DDS implementation
  bool no_plots = false;
};

/// Starts the coordinator and one robosync-agent per robot (the executables next to this one),
/// supervises them (Ctrl-C is forwarded; the first failure stops the rest) and writes the run
/// summary into `out`. Returns the exit status: 0 when the run completed, 1 when a process failed,
/// 130 when interrupted.
int launch(const LaunchOptions& options);

}  // namespace robosync::deploy
