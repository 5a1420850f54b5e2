#pragma once

// `robosync launch`: a swarm's coordinator and agents as processes on this host, supervised
// (docs/dds.md).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::deploy {

struct LaunchOptions {
  std::string file;  ///< the swarm file
  std::string out;   ///< the run's folder
  std::optional<int> domain;
  std::optional<std::string> middleware;  ///< every process on this DDS implementation
  bool no_plots = false;
  /// A launch per host (docs/hosts.md): only these robots' agents here. Empty: every robot, or,
  /// when the file places its processes on hosts (robots[i].host), those placed on this machine.
  std::vector<std::string> robots;
  /// Whether this host runs the coordinator; must be given with `robots` (exactly one host
  /// runs it); without `robots` the coordinator runs unless it is false.
  std::optional<bool> coordinator;
};

/// The robots and whether the coordinator of `options` run on this host. Throws
/// std::invalid_argument for a robot that is not in `spec`, a robot named twice, or `robots`
/// without a word on the coordinator.
struct LaunchSet {
  std::vector<std::string> robots;
  bool coordinator = true;
  bool whole_swarm = true;  ///< every robot and the coordinator: the summary can be written here
};
[[nodiscard]] LaunchSet launch_set(const swarm::SwarmSpec& spec, const LaunchOptions& options);

/// Starts the coordinator and one robosync-agent per robot of launch_set() (the executables next
/// to this one), supervises them (Ctrl-C is forwarded; the first failure stops the rest) and, when
/// the whole swarm ran here, writes the run summary into `out` (else `robosync summarize` merges
/// the hosts' folders).
struct LaunchResult {
  int exit_code = 0;        ///< 0: the run completed; 1: a process failed; 130: interrupted
  bool summarized = false;  ///< DIR/summary.json written (the whole swarm ran here)
};
LaunchResult launch(const LaunchOptions& options);

/// What a dead process's log says of its death: the last line that reads like a cause (a failed
/// assertion, an uncaught exception, an error logged by robosync or Fast DDS); empty when none
/// does (a bare abort() or a signal from outside prints nothing). A vendor's abort (Fast DDS
/// 2.9.1's PDP.cpp assertion) is reported with it.
[[nodiscard]] std::string death_message(const std::filesystem::path& log);

}  // namespace robosync::deploy
