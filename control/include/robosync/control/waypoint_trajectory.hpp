#pragma once

// A trajectory through timed waypoints, interpolated segment by segment with the polynomial the
// waypoints' data allow, as ROS 2's joint_trajectory_controller does for a
// trajectory_msgs/JointTrajectory: positions, velocities and accelerations at both ends of a
// segment give a quintic, positions and velocities a cubic, positions alone a straight line.

#include <vector>

#include "robosync/control/trajectory.hpp"

namespace robosync::control {

/// One waypoint: the position at time t, and the velocity and acceleration when known (empty
/// vectors when not).
struct Waypoint {
  double t = 0.0;
  Vector pos;
  Vector vel;  ///< empty: not given
  Vector acc;  ///< empty: not given (only used together with vel)
};

/// r(t) through waypoints w_0 … w_m at strictly increasing times, w_0.t = 0 (the start). On
/// segment [w_i, w_i+1] of length T, with s = t − w_i.t:
///   both ends have pos, vel, acc:  quintic Hermite (r, ṙ, r̈ match at both ends)
///   both ends have pos, vel:       cubic Hermite (r, ṙ match; r̈ linear in s)
///   otherwise:                     linear (ṙ = (p_i+1 − p_i)/T, r̈ = 0)
/// For t < 0 the start position is held and past the last waypoint its position (ṙ = r̈ = 0
/// both). A single waypoint is a hold.
class WaypointTrajectory final : public Trajectory {
 public:
  /// Throws std::invalid_argument (saying which waypoint and field) on an empty list, w_0.t ≠ 0,
  /// times not strictly increasing or not finite, sizes that differ from w_0.pos, or non-finite values.
  explicit WaypointTrajectory(std::vector<Waypoint> waypoints);
  [[nodiscard]] int dim() const noexcept override { return static_cast<int>(dim_); }
  [[nodiscard]] double duration() const noexcept override { return times_.back(); }
  void evaluate(double t, TrajectorySample& out) const noexcept override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] std::unique_ptr<Trajectory> clone() const override;

  /// The polynomial order of segment i (1, 3 or 5), for tests and logs.
  [[nodiscard]] int order(std::size_t segment) const { return orders_.at(segment); }

 private:
  Eigen::Index dim_ = 0;
  std::vector<double> times_;              // waypoint times, times_[0] = 0
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 6>> coeffs_;  // per segment: r = Σ c_k s^k
  std::vector<int> orders_;
  Vector hold_end_;
  Vector hold_start_;
};

}  // namespace robosync::control
