#pragma once

#include <Eigen/Core>
#include <vector>

#include "robosync/control/coupling.hpp"

namespace robosync::control {

/// The larger of two errors, NaN when either is: std::max(x, NaN) is x, which would report a
/// diverged robot (NaN error) as one with no error at all.
[[nodiscard]] double max_or_nan(double a, double b) noexcept;

/// Running statistics of one scalar error signal (a NaN sample makes `max` NaN for good).
struct ErrorStats {
  double final = 0.0;
  double max = 0.0;
  double sum_squares = 0.0;
  long samples = 0;

  void add(double e) noexcept;
  [[nodiscard]] double rms() const noexcept;
};

/// Synchronization and tracking errors of a swarm (seed A's goals q_i = q_j and q_i = q_d):
/// per edge e_ij = ‖q_i − q_j‖, a robot's sync error is the max over its edges (both directions),
/// the swarm's the max over all edges; tracking error ‖q_i − q_d‖. All in the joint space units.
class SwarmMetrics {
 public:
  /// Throws std::invalid_argument when the graph has no robots.
  explicit SwarmMetrics(const CouplingGraph& graph);

  /// Records one instant. `q[i]` is robot i's position, `desired[i]` the q_d it tracks.
  /// Returns nothing; per-instant values are available from last_*().
  void add(const std::vector<Vector>& q, const std::vector<Vector>& desired);

  [[nodiscard]] int robots() const noexcept { return static_cast<int>(tracking_.size()); }
  [[nodiscard]] const ErrorStats& tracking(int robot) const { return tracking_.at(robot); }
  [[nodiscard]] const ErrorStats& sync(int robot) const { return sync_.at(robot); }
  [[nodiscard]] const ErrorStats& swarm_sync() const noexcept { return swarm_sync_; }
  [[nodiscard]] double last_sync(int robot) const { return last_sync_.at(robot); }
  [[nodiscard]] double last_tracking(int robot) const { return last_tracking_.at(robot); }

 private:
  std::vector<std::pair<int, int>> edges_;  // undirected, i < j
  std::vector<ErrorStats> tracking_, sync_;
  ErrorStats swarm_sync_;
  std::vector<double> last_sync_, last_tracking_;
};

}  // namespace robosync::control
