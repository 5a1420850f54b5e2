// A ROS 2 JointTrajectory as the coordinator's desired trajectory (cli/src/ros2_trajectory.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include "robosync/ros2/ros2_trajectory.hpp"

namespace robosync::ros2 {
namespace {

using control::Vector;
using transport::ros2::JointTrajectoryMessage;
using transport::ros2::JointTrajectoryPoint;

Vector v2(double a, double b) { return (Vector(2) << a, b).finished(); }
constexpr transport::TimeNs kNow = 50'000'000'000;  // the swarm clock (monotonic) now
constexpr transport::TimeNs kOffset = 1'700'000'000'000'000'000;  // realtime − monotonic

JointTrajectoryMessage message(std::vector<std::string> names, std::vector<JointTrajectoryPoint> points) {
  JointTrajectoryMessage m;
  m.joint_names = std::move(names);
  m.points = std::move(points);
  return m;
}

control::TrajectorySample moving() { return {v2(0.1, 0.2), v2(0.3, -0.1), v2(0.0, 0.5)}; }

std::string refusal(const JointTrajectoryMessage& m) {
  try {
    (void)plan_ros2_trajectory(m, {"shoulder", "elbow"}, moving(), kNow, kOffset);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Ros2Trajectory, StartsFromTheCurrentSampleAndReordersJointsByName) {
  const auto m = message({"elbow", "shoulder"}, {{v2(0.5, -0.4), v2(0, 0), {}, {}, 1'000'000'000}});
  const auto plan = plan_ros2_trajectory(m, {"shoulder", "elbow"}, moving(), kNow, kOffset);
  EXPECT_EQ(plan.origin, kNow);
  EXPECT_EQ(plan.points_used, 1U);
  auto s = plan.trajectory->make_sample();
  plan.trajectory->evaluate(1e-9, s);
  EXPECT_NEAR(s.pos[0], 0.1, 1e-8);
  EXPECT_NEAR(s.vel[0], 0.3, 1e-6) << "the current velocity goes on: no jump";
  plan.trajectory->evaluate(1.0, s);
  EXPECT_EQ(s.pos, v2(-0.4, 0.5)) << "shoulder first, as the swarm file names them";
}

TEST(Ros2Trajectory, AStampInThePastSkipsThePointsAlreadyPassed) {
  auto m = message({"shoulder", "elbow"}, {{v2(1, 1), {}, {}, {}, 1'000'000'000}, {v2(2, 2), {}, {}, {}, 3'000'000'000}});
  m.stamp = transport::ros2::to_stamp(kNow + kOffset - 2'000'000'000);  // started 2 s ago
  const auto plan = plan_ros2_trajectory(m, {"shoulder", "elbow"}, moving(), kNow, kOffset);
  EXPECT_EQ(plan.points_skipped, 1U);
  EXPECT_EQ(plan.points_used, 1U);
  EXPECT_DOUBLE_EQ(plan.trajectory->duration(), 1.0) << "the second point is 1 s away";
  EXPECT_EQ(ros2_trajectory_start(m, kNow, kOffset), kNow - 2'000'000'000);
  m.stamp = {};
  EXPECT_EQ(ros2_trajectory_start(m, kNow, kOffset), kNow) << "a zero stamp means now";
}

TEST(Ros2Trajectory, NoPointsHoldsTheCurrentPosition) {
  const auto plan = plan_ros2_trajectory(message({"shoulder", "elbow"}, {}), {"shoulder", "elbow"}, moving(), kNow, kOffset);
  auto s = plan.trajectory->make_sample();
  plan.trajectory->evaluate(5.0, s);
  EXPECT_EQ(s.pos, v2(0.1, 0.2));
  EXPECT_EQ(s.vel, v2(0, 0));
}

TEST(Ros2Trajectory, WhatCannotBeFollowedIsRefusedWithTheReason) {
  const JointTrajectoryPoint ok{v2(0, 0), {}, {}, {}, 1'000'000'000};
  EXPECT_NE(refusal(message({"shoulder"}, {ok})).find("1 names, the swarm's joints are 2 (shoulder, elbow)"), std::string::npos);
  EXPECT_NE(refusal(message({"shoulder", "wrist"}, {ok})).find("unknown joint 'wrist'"), std::string::npos);
  EXPECT_NE(refusal(message({"elbow", "elbow"}, {ok})).find("named twice"), std::string::npos);
  EXPECT_NE(refusal(message({"shoulder", "elbow"}, {{Vector::Zero(3), {}, {}, {}, 1}})).find("points[0].positions has 3"),
            std::string::npos);
  EXPECT_NE(refusal(message({"shoulder", "elbow"}, {{v2(0, 0), Vector::Zero(1), {}, {}, 1}})).find("points[0].velocities has 1"),
            std::string::npos);
  EXPECT_NE(refusal(message({"shoulder", "elbow"}, {{v2(0, 0), {}, v2(0, 0), {}, 1}})).find("accelerations but no velocities"),
            std::string::npos);
  EXPECT_NE(refusal(message({"shoulder", "elbow"}, {{v2(0, NAN), {}, {}, {}, 1}})).find("points[0].positions[1] is not finite"),
            std::string::npos);
  // Finite but no joint's: near DBL_MAX the interpolation overflowed to an infinite q_d.
  EXPECT_NE(refusal(message({"shoulder", "elbow"}, {{v2(0, 1.7e308), {}, {}, {}, 1}})).find("points[0].positions[1] = "),
            std::string::npos);
  EXPECT_NE(refusal(message({"shoulder", "elbow"}, {{v2(0, 0), v2(-2e6, 0), {}, {}, 1}})).find("beyond ±1e6"), std::string::npos);
  EXPECT_NE(refusal(message({"shoulder", "elbow"}, {ok, ok})).find("points[1].time_from_start is not after"), std::string::npos);
  EXPECT_NE(refusal(message({"shoulder", "elbow"}, {{v2(0, 0), {}, {}, {}, -1}})).find("negative"), std::string::npos);
  auto old = message({"shoulder", "elbow"}, {ok});
  old.stamp = transport::ros2::to_stamp(kNow + kOffset - 5'000'000'000);
  EXPECT_NE(refusal(old).find("every point's instant"), std::string::npos);
}

}  // namespace
}  // namespace robosync::ros2
