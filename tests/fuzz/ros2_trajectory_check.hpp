#pragma once

// The property the ROS 2 trajectory fuzzer checks, shared with its regression test
// (tests/unit/ros2/fuzz_regression_test.cpp), which replays tests/fuzz/regressions/ros2_trajectory/.
//
// The bytes are read as a trajectory_msgs/msg/JointTrajectory as the coordinator's ROS 2 input
// receives it (ros2.desired_trajectory: any ROS 2 node may publish one): joint names (right,
// unknown, repeated, missing), a stamp (zero, past, future, raw), points with any sizes, any
// values (NaN, ±Inf, 1e300, raw bits) and any time_from_start. Whatever arrives, the planner
// refuses it with std::invalid_argument, or the q_d, q̇_d, q̈_d it streams from then on start
// where q_d is (no jump) and are finite at every instant.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_bytes.hpp"
#include "robosync/ros2/ros2_trajectory.hpp"

namespace robosync::fuzz {

inline void check_ros2_trajectory(const std::uint8_t* data, std::size_t size) {
  using control::Vector;
  constexpr transport::TimeNs kSecond = 1'000'000'000;
  Bytes in(data, size);
  const std::vector<std::string> joints{"j1", "j2"};

  transport::ros2::JointTrajectoryMessage m;
  // Mostly a zero stamp ("now", as ROS 2 tools send); else one about now, or raw.
  const std::uint8_t stamp = in.u8();
  if (stamp >= 200) {
    m.stamp.sec = in.raw<std::int32_t>();
    m.stamp.nanosec = in.raw<std::uint32_t>();
  } else if (stamp >= 128) {
    m.stamp.sec = 1'700'000'000 + (static_cast<int>(stamp) - 164);
  }
  static const char* const kNames[] = {"j1", "j2", "j3", "", "j1"};
  const int names = in.u8() % 4;
  for (int i = 0; i < names; ++i) m.joint_names.emplace_back(kNames[in.u8() % 5]);
  if (names == 2 && in.u8() < 128) m.joint_names = {"j2", "j1"};  // the common reordered case
  const int points = in.u8() % 9;
  std::int64_t t = 0;
  for (int i = 0; i < points; ++i) {
    transport::ros2::JointTrajectoryPoint p;
    auto vec = [&](bool usually_full) {
      const std::uint8_t k = in.u8();
      const int n = usually_full ? (k < 200 ? 2 : k % 4) : (k < 100 ? 0 : k < 220 ? 2 : k % 4);
      Vector v(n);
      for (int j = 0; j < n; ++j) v[j] = in.value();
      return v;
    };
    p.positions = vec(true);
    p.velocities = vec(false);
    p.accelerations = vec(false);
    const std::uint8_t dt = in.u8();
    // Any int64 is a time_from_start the wire can carry: the steps wrap rather than overflow.
    const std::int64_t step = static_cast<std::int64_t>(dt) * (kSecond / 50) - (dt < 8 ? kSecond : 0);
    t = dt >= 240 ? in.raw<std::int64_t>() : static_cast<std::int64_t>(static_cast<std::uint64_t>(t) + static_cast<std::uint64_t>(step));
    p.time_from_start = t;
    m.points.push_back(std::move(p));
  }

  control::TrajectorySample current;
  current.pos = Vector::Constant(2, 0.2);
  current.vel = Vector::Constant(2, -0.1);
  current.acc = Vector::Zero(2);
  const transport::TimeNs now = 1'700'000'000 * kSecond, realtime_minus_monotonic = 0;
  ros2::Ros2TrajectoryPlan plan;
  try {
    plan = ros2::plan_ros2_trajectory(m, joints, current, now, realtime_minus_monotonic);
  } catch (const std::invalid_argument&) {
    return;  // refused with a reason: the current trajectory goes on
  }
  if (!plan.trajectory || plan.trajectory->dim() != 2) sample_property_broken("an accepted plan of the wrong dimension");
  if (plan.points_used + plan.points_skipped != m.points.size()) sample_property_broken("points neither used nor skipped");

  auto q = plan.trajectory->make_sample();
  plan.trajectory->evaluate(0.0, q);
  if (!((q.pos - current.pos).cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + current.pos.cwiseAbs().maxCoeff()))) {
    sample_property_broken("q_d jumps when the message is taken");
  }
  const double end = std::min(plan.trajectory->duration(), 1e6) + 1.0;
  for (int k = 0; k <= 64; ++k) {
    plan.trajectory->evaluate(end * k / 64.0, q);
    if (!q.pos.allFinite() || !q.vel.allFinite() || !q.acc.allFinite()) sample_property_broken("a non-finite q_d");
  }
}

}  // namespace robosync::fuzz
