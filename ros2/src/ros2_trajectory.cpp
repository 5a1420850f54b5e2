#include "robosync/ros2/ros2_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "robosync/control/waypoint_trajectory.hpp"

namespace robosync::ros2 {

namespace {

using control::Vector;

std::string list(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

[[noreturn]] void refuse(const std::string& why) { throw std::invalid_argument(why); }

/// The largest magnitude taken as a joint position, velocity or acceleration (rad, m, and per s,
/// per s²). Larger finite values are no joint's; near DBL_MAX the interpolation through them
/// overflows, and the swarm would be streamed an infinite q_d (found by fuzz_ros2_trajectory).
constexpr double kMaxMagnitude = 1e6;

/// `v` in the swarm's joint order (perm[i]: the swarm index of the message's joint i); empty stays empty.
Vector reorder(const Vector& v, const std::vector<Eigen::Index>& perm, const std::string& field) {
  if (v.size() == 0) return v;
  if (v.size() != static_cast<Eigen::Index>(perm.size())) {
    refuse(field + " has " + std::to_string(v.size()) + " values, expected " + std::to_string(perm.size()) +
           " (one per joint name) or none");
  }
  Vector out(v.size());
  for (std::size_t i = 0; i < perm.size(); ++i) {
    const double x = v[static_cast<Eigen::Index>(i)];
    if (!std::isfinite(x)) refuse(field + "[" + std::to_string(i) + "] is not finite");
    if (std::abs(x) > kMaxMagnitude) {
      refuse(field + "[" + std::to_string(i) + "] = " + std::to_string(x) + " is beyond ±1e6 (no joint's value)");
    }
    out[perm[i]] = x;
  }
  return out;
}

}  // namespace

transport::TimeNs ros2_trajectory_start(const transport::ros2::JointTrajectoryMessage& m, transport::TimeNs now,
                                        transport::TimeNs realtime_minus_monotonic) noexcept {
  // ROS 2 convention (joint_trajectory_controller): a zero stamp means "now".
  if (m.stamp.sec == 0 && m.stamp.nanosec == 0) return now;
  return transport::ros2::from_stamp(m.stamp) - realtime_minus_monotonic;
}

Ros2TrajectoryPlan plan_ros2_trajectory(const transport::ros2::JointTrajectoryMessage& m,
                                        const std::vector<std::string>& joint_names,
                                        const control::TrajectorySample& current, transport::TimeNs now,
                                        transport::TimeNs realtime_minus_monotonic) {
  if (m.joint_names.size() != joint_names.size()) {
    refuse("joint_names has " + std::to_string(m.joint_names.size()) + " names, the swarm's joints are " +
           std::to_string(joint_names.size()) + " (" + list(joint_names) + ")");
  }
  std::vector<Eigen::Index> perm(joint_names.size(), -1);
  std::vector<bool> taken(joint_names.size(), false);
  for (std::size_t i = 0; i < m.joint_names.size(); ++i) {
    const auto it = std::find(joint_names.begin(), joint_names.end(), m.joint_names[i]);
    if (it == joint_names.end()) refuse("unknown joint '" + m.joint_names[i] + "' (the swarm's: " + list(joint_names) + ")");
    const auto j = static_cast<std::size_t>(it - joint_names.begin());
    if (taken[j]) refuse("joint '" + m.joint_names[i] + "' is named twice");
    taken[j] = true;
    perm[i] = static_cast<Eigen::Index>(j);
  }

  const transport::TimeNs start = ros2_trajectory_start(m, now, realtime_minus_monotonic);
  const double offset = transport::to_seconds(start - now);  // <= 0 once the start has come
  Ros2TrajectoryPlan plan;
  plan.origin = now;
  std::vector<control::Waypoint> w{{0.0, current.pos, current.vel, current.acc}};
  double previous = -1.0;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    const auto& p = m.points[i];
    const std::string at = "points[" + std::to_string(i) + "]";
    const double tfs = transport::to_seconds(p.time_from_start);
    if (!(tfs >= 0.0)) refuse(at + ".time_from_start is negative");
    if (!(tfs > previous)) refuse(at + ".time_from_start is not after the previous point's");
    previous = tfs;
    if (p.positions.size() != static_cast<Eigen::Index>(joint_names.size())) {
      refuse(at + ".positions has " + std::to_string(p.positions.size()) + " values, expected " +
             std::to_string(joint_names.size()));
    }
    if (p.accelerations.size() > 0 && p.velocities.size() == 0) refuse(at + " has accelerations but no velocities");
    control::Waypoint wp{offset + tfs, reorder(p.positions, perm, at + ".positions"),
                         reorder(p.velocities, perm, at + ".velocities"), reorder(p.accelerations, perm, at + ".accelerations")};
    // effort is not used: every agent computes its own torque.
    if (wp.t <= 0.0) {  // its instant has passed: q_d is never made to jump back to it
      ++plan.points_skipped;
      continue;
    }
    w.push_back(std::move(wp));
  }
  if (!m.points.empty() && w.size() == 1) refuse("every point's instant (header.stamp + time_from_start) has passed");
  if (m.points.empty()) {
    // An empty trajectory stops the motion where q_d is (joint_trajectory_controller: cancel and hold).
    w.front().vel = Vector();
    w.front().acc = Vector();
  }
  plan.points_used = w.size() - 1;
  plan.trajectory = std::make_unique<control::WaypointTrajectory>(std::move(w));
  return plan;
}

}  // namespace robosync::ros2
