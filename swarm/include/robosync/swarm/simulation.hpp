#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "robosync/agent/agent.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/control/metrics.hpp"

namespace robosync::swarm {

struct RobotResult {
  std::string id;
  control::ErrorStats sync;
  control::ErrorStats tracking;
  agent::AgentCounters counters;
  agent::SafeStop safe_stop;
  std::uint64_t samples_sent = 0;       ///< samples this robot's peers sent it (all links in)
  std::uint64_t samples_delivered = 0;  ///< of which arrived
  std::uint64_t samples_lost = 0;       ///< lost to link loss or an offline end
  /// Ages (the robot's clock at the step − the sample's stamp) of the peer samples its steps
  /// used, over all peers and steps [s]; NaN when it used none.
  double peer_age_min_s = NAN, peer_age_mean_s = NAN, peer_age_max_s = NAN;
  std::uint64_t peer_age_count = 0;
  /// The CSV's "log" entry (StateCsv::health_json); null without an output folder.
  nlohmann::json log;
  /// The record's "record" entry (AgentRecordFile::health_json); null when it kept none.
  nlohmann::json record;
  /// hardware ros2_control: the measurement delay the sim modeled [s]; negative for hardware sim.
  double measurement_delay_s = -1.0;
};

struct SimResult {
  std::string swarm;
  long steps = 0;
  double simulated_s = 0.0;
  double wall_s = 0.0;
  /// The process's peak resident memory at the end of the run (in `sim`'s last line, not in
  /// summary.json, which stays the same for the same spec and seed).
  double peak_rss_mib = 0.0;
  std::size_t coupling_edges = 0;  ///< directed edges of the coupling graph
  std::vector<RobotResult> robots;
  double max_final_sync_error = 0.0;
  double max_final_tracking_error = 0.0;
  /// A plant state went non-finite: the run stopped there and the errors are NaN.
  bool diverged = false;
  double diverged_at_s = 0.0;
  std::string diverged_robot;
};

struct SimOptions {
  std::filesystem::path out_dir;  ///< where <id>.csv and summary.json go; empty: write nothing
  /// Also render DIR/errors.png (sync and tracking error against time, per robot) with gnuplot;
  /// skipped with a warning where gnuplot is missing.
  bool plots = true;
  /// Called about every 10 % of the run with (simulated time, duration, swarm sync error now).
  std::function<void(double, double, double)> progress;
  /// The spec comes from load_swarm_file, which has checked its coupling (M_c's condition
  /// number): run_simulation skips its own check (over a second for 1,000 robots).
  bool coupling_checked = false;
};

/// Runs the whole swarm in one process in virtual time (`robosync sim`): one Agent, plant
/// simulator and SimNetwork endpoint per robot, the coordinator streaming q_d through the same
/// network. Deterministic: the same spec gives bit-identical outputs.
///
/// Each control instant t_k: (1) the coordinator publishes q_d(t_k); (2) the network delivers
/// what has arrived by t_k and applies dropouts; (3) every agent steps from its arm's measured
/// state; (4) errors are recorded and a CSV row written; (5) every plant advances one period
/// under its held command.
SimResult run_simulation(const SwarmSpec& swarm, const SimOptions& options);

/// Writes DIR/summary.json for a result (also done by run_simulation when out_dir is set).
void write_summary(const SwarmSpec& swarm, const SimResult& result, const std::filesystem::path& file);

}  // namespace robosync::swarm
