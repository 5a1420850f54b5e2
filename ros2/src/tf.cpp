#include "robosync/ros2/tf.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "robosync/ros2/urdf.hpp"

namespace robosync::ros2 {
namespace {

using transport::ros2::Pose;

/// A turn by `angle` about z: the quaternion (0, 0, sin(angle/2), cos(angle/2)).
Pose about_z(double x, double y, double angle) noexcept {
  return {.x = x, .y = y, .z = 0.0, .qx = 0.0, .qy = 0.0, .qz = std::sin(angle / 2.0), .qw = std::cos(angle / 2.0)};
}

double reach(const swarm::RobotSpec& r) {
  double l = 0.0;
  for (const auto& link : r.plant.links) l += link.length;
  return l;
}

}  // namespace

RobotFrames robot_frames(const swarm::RobotSpec& robot, const swarm::BasePose& base) {
  const std::string p = frame_prefix(robot.id);
  const std::size_t n = robot.plant.links.size();
  RobotFrames f;
  f.fixed.push_back({kWorldFrame, p + "base_link", about_z(base.x, base.y, base.yaw)});
  // The URDF's plane_joint: a vertical arm's plane is base_link turned +90° about x.
  Pose plane;
  if (robot.plant.plane == plants::Plane::Vertical) {
    plane.qx = std::sin(std::numbers::pi / 4.0);
    plane.qw = std::cos(std::numbers::pi / 4.0);
  }
  f.fixed.push_back({p + "base_link", p + "plane", plane});
  f.fixed.push_back({p + "link" + std::to_string(n), p + "tool", Pose{.x = robot.plant.links.back().length}});
  std::string parent = p + "plane";
  for (std::size_t i = 0; i < n; ++i) {
    std::string child = p + "link" + std::to_string(i + 1);
    f.moving.emplace_back(parent, child);
    parent = std::move(child);
  }
  return f;
}

swarm::BasePose base_of(const swarm::SwarmSpec& spec, int robot) {
  const auto& r = spec.robots[static_cast<std::size_t>(robot)];
  if (r.base) return *r.base;
  double longest = 0.0;
  for (const auto& other : spec.robots) longest = std::max(longest, reach(other));
  return {.x = 0.0, .y = 2.0 * longest * robot, .yaw = 0.0};
}

void joint_poses(const std::vector<plants::PlanarLink>& links, const swarm::Vector& q, Pose* out) noexcept {
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    const double x = i == 0 ? 0.0 : links[static_cast<std::size_t>(i - 1)].length;
    out[i] = about_z(x, 0.0, q[i]);
  }
}

}  // namespace robosync::ros2
