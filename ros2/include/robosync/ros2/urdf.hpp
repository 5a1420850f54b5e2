#pragma once

// A robot's URDF made from the plant model robosync simulates or drives (docs/ros2.md, "The arm
// as a URDF"): what RViz's RobotModel display and robot_state_publisher need, with no file to
// write by hand. Every plant kind is a planar chain (plants::PlanarArm: the generic n-link arm,
// seed B's SCARA, seed C's redundant 3R), so one description covers them.
//
// Frames, all prefixed (`arm1/` for robot arm1, so the arms of a swarm never share a frame):
//   <p>base_link ─fixed─ <p>plane ─<joint 1>─ <p>link1 ─ … ─<joint n>─ <p>link<n> ─fixed─ <p>tool
// <p>plane is the plant's own frame: x, y span the plane of motion (y up for a vertical arm,
// against gravity), joint axes are its z. For a horizontal arm it is base_link itself; for a
// vertical one it is base_link turned +90° about x, so the arm stands in base_link's x-z plane
// with ROS's z up (REP 103). Joint i sits at the end of link i−1 (x = l_{i−1}); the tool frame at
// the end of link n, where the plant's end_effector() is.
//
// Dynamics as the plant has them: a link's mass, its centre of mass on the link's x axis, its
// moment of inertia about the joint axis through the centre of mass (izz; iyy the same, a thin
// rod's, ixx 0: the planar model knows no other), the joint's viscous friction as URDF damping.
// Limits from the robot's `limits:` (q_min/q_max: a revolute joint; none: continuous; qd_max the
// velocity limit, 0 when the swarm gives none, since URDF's <limit> requires one). URDF's effort
// limit is 0: robosync has no torque limit, and robot_state_publisher and RViz do not read it.
// Not in URDF's vocabulary, so not here: a joint's armature (reflected rotor inertia) and input gain.

#include <string>
#include <vector>

#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::ros2 {

/// The frame prefix of robot `robot_id`: "<robot_id>/".
[[nodiscard]] std::string frame_prefix(const std::string& robot_id);

/// The URDF (an XML document) of `robot`, its joints named `joint_names` (one per joint; the
/// swarm file's ros2.joint_names). Throws std::invalid_argument when the names do not fit.
[[nodiscard]] std::string robot_urdf(const swarm::RobotSpec& robot, const std::vector<std::string>& joint_names);

}  // namespace robosync::ros2
