#pragma once

// `robosync sweep`: swarm synchronization against one network impairment (one-way delay, jitter
// or loss), each point a full run, side by side in the simulation and in real processes over
// real DDS with the same per-link impairment (docs/impairment.md).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace robosync::lab {

struct SweepOptions {
  std::filesystem::path swarm;  ///< the swarm file every point starts from
  std::filesystem::path out;
  /// delay | jitter | loss: set on network.default and every network.links entry; clock_offset: the
  /// first robot's clock (clocks:), sim leg only.
  std::string param = "delay";
  std::vector<double> values{0.0, 0.005, 0.01, 0.02, 0.05};
  /// sim: `robosync sim` (in this process); dds: `robosync launch` with network.apply_to_dds;
  /// netem: `robosync launch` in a network namespace whose loopback has a netem qdisc (skipped
  /// with a message where the kernel has no sch_netem).
  std::vector<std::string> legs{"sim", "dds", "netem"};
  /// agent.peer_prediction of each variant (none | taylor | reference | kinematic); empty: the file's.
  std::vector<std::string> predictions;
  std::optional<double> duration_s;  ///< overrides the file's duration
  std::optional<int> domain;         ///< overrides the file's dds.domain
  /// A run is stable when it did not diverge, every agent completed and its final synchronization
  /// error (max over robots) is below this, in the coupling space's units.
  double stable_below = 0.05;
  bool plots = true;
  std::string command_line;
};

/// Writes DIR/<point>/swarm.yaml and each leg's run folder under it, DIR/sweep.csv,
/// DIR/summary.json and DIR/sweep_<param>.png. Returns the exit status (0: every run completed).
int run_sweep(const SweepOptions& o);

/// The swarm file of one point: `file` with `param` = `value` on network.default and on every
/// network.links entry, network.apply_to_dds as given, its own name (the DDS partition), and
/// agent.peer_prediction, duration and dds.domain where given. Throws SwarmFileError as the loader does.
[[nodiscard]] std::string sweep_point_yaml(const std::filesystem::path& file, const std::string& param, double value,
                                           bool apply_to_dds, const std::string& name,
                                           const std::optional<std::string>& prediction,
                                           const std::optional<double>& duration_s, const std::optional<int>& domain);

/// Why the netem leg cannot run here (no `ip`/`tc`, not root, no sch_netem in the kernel: tc's own
/// words), or nullopt when a netem qdisc could be added in a scratch network namespace.
[[nodiscard]] std::optional<std::string> netem_unavailable();

}  // namespace robosync::lab
