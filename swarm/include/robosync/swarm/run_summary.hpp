#pragma once

// The summary of a distributed run, wherever its processes ran (`robosync launch` on this host,
// `robosync compose` in containers, agents started by hand): the per-robot files the agents and
// the coordinator left in one folder merged into DIR/summary.json and DIR/errors.png.

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/transport/messages.hpp"

namespace robosync::swarm {

struct RunSummaryOptions {
  std::string mode = "launch";  ///< summary.json "mode"
  bool plots = true;            ///< render DIR/errors.png (when gnuplot is installed)
  /// The steady-clock instant discovery is timed from; without it, the coordinator's start
  /// (coordinator.json). CLOCK_MONOTONIC is one clock for every process and container of a host.
  std::optional<transport::TimeNs> started_at;
  /// Keys added to each robot's entry (launch: its pid; compose: its container and address).
  std::map<std::string, nlohmann::json> per_robot;
};

/// Reads DIR/<id>.csv and DIR/<id>.json of every robot and DIR/coordinator.json, recomputes the
/// swarm's errors on the common time grid (robots that were restarted or left early take part
/// where their logs overlap) and writes DIR/summary.json (the fields of `robosync sim` plus the
/// per-process ones) and DIR/errors.png. Throws std::runtime_error when a robot has no CSV or
/// the logs share no instant.
nlohmann::json write_run_summary(const SwarmSpec& spec, const std::filesystem::path& dir, const RunSummaryOptions& options);

/// Gathers into `out` the files one run left in several folders (a launch per host,
/// docs/hosts.md): each robot's <id>.csv, <id>.json and <id>.log from the one folder that has
/// its CSV, and coordinator.json from the one that has it. Throws std::runtime_error naming the
/// robot and the folders when a robot's CSV is in none or in two of them. Returns one line per
/// file copied (a folder that is `out` itself is left as it is).
std::vector<std::string> merge_run_folders(const SwarmSpec& spec, const std::vector<std::filesystem::path>& dirs,
                                           const std::filesystem::path& out);

/// One line per robot and the swarm's figures, on the log (what `robosync launch` prints).
void log_run_summary(const SwarmSpec& spec, const nlohmann::json& summary, const std::string& who);

}  // namespace robosync::swarm
