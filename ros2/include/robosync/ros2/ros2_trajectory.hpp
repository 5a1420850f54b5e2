#pragma once

// A trajectory_msgs/msg/JointTrajectory from ROS 2 as the coordinator's desired trajectory
// (ros2.desired_trajectory; docs/ros2.md, "Driving a swarm from ROS 2").

#include <memory>
#include <string>
#include <vector>

#include "robosync/control/trajectory.hpp"
#include "robosync/transport/ros2.hpp"

namespace robosync::ros2 {

/// The trajectory a message becomes: q_d(t) for t measured from `origin` on the swarm clock.
struct Ros2TrajectoryPlan {
  std::unique_ptr<control::Trajectory> trajectory;
  transport::TimeNs origin = 0;
  std::size_t points_used = 0;     ///< after skipping those already passed
  std::size_t points_skipped = 0;
};

/// When message `m` starts, on the swarm clock: `now` for a zero header.stamp, else the stamp
/// (ROS time, i.e. CLOCK_REALTIME) less `realtime_minus_monotonic`.
[[nodiscard]] transport::TimeNs ros2_trajectory_start(const transport::ros2::JointTrajectoryMessage& m, transport::TimeNs now,
                                                      transport::TimeNs realtime_minus_monotonic) noexcept;

/// Turns `m` into the desired trajectory from instant `now` on (no earlier than its start): its
/// joints reordered to `joint_names`, starting from `current` (the q_d, q̇_d, q̈_d being streamed
/// now, so q_d never jumps), through every point whose instant (start + time_from_start) is after
/// `now`, each segment interpolated as control::WaypointTrajectory does; no points is a hold at
/// the current q_d. Throws std::invalid_argument with the reason for a message that cannot be
/// followed (other joints, sizes, non-finite values, times not increasing, every point passed).
[[nodiscard]] Ros2TrajectoryPlan plan_ros2_trajectory(const transport::ros2::JointTrajectoryMessage& m,
                                                      const std::vector<std::string>& joint_names,
                                                      const control::TrajectorySample& current, transport::TimeNs now,
                                                      transport::TimeNs realtime_minus_monotonic);

}  // namespace robosync::ros2
