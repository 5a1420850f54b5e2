#pragma once

// A robot's frames as robot_state_publisher would publish them from its URDF (urdf.hpp): the
// fixed joints' transforms once on /tf_static, the moving joints' on /tf at every mirror sample
// (docs/ros2.md, "The arms in RViz"). Frame names are the URDF's (prefixed per robot), under
// one `world` frame in which each robot's base_link stands at its `base:` pose.

#include <string>
#include <utility>
#include <vector>

#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/transport/ros2.hpp"

namespace robosync::ros2 {

/// The frame every robot's base_link hangs from: RViz's usual fixed frame.
inline constexpr const char* kWorldFrame = "world";

struct RobotFrames {
  /// world → base_link (the base pose), base_link → plane, link<n> → tool.
  std::vector<transport::ros2::FrameTransform> fixed;
  /// (parent, child) of joint i, i = 1..n: plane → link1, link1 → link2, …
  std::vector<std::pair<std::string, std::string>> moving;
};

/// `robot`'s frames with its base at `base` in the world frame.
[[nodiscard]] RobotFrames robot_frames(const swarm::RobotSpec& robot, const swarm::BasePose& base);

/// Where robots[robot] stands in the world: its `base:`, or, without one, in a row along the
/// world's y axis, one place per robot in the file's order, places twice the longest arm's reach
/// apart (so no two arms can touch, whatever their joints do).
[[nodiscard]] swarm::BasePose base_of(const swarm::SwarmSpec& spec, int robot);

/// The moving joints' transforms at joint angles `q` (the i-th in RobotFrames::moving's order):
/// joint i sits at x = l_{i−1} of its parent (0 for the first) and turns by q_i about z. `out`
/// holds q.size() poses. Real-time safe: no allocation.
void joint_poses(const std::vector<plants::PlanarLink>& links, const swarm::Vector& q, transport::ros2::Pose* out) noexcept;

}  // namespace robosync::ros2
