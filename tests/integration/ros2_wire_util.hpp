#pragma once

// What the ROS 2 wire tests share (ros2_wire_test.cpp: plain Cyclone peers of Fast DDS endpoints;
// ros2_wire_fastdds_test.cpp: plain Fast DDS peers of Cyclone endpoints). Each test executable
// links one vendor's generated ROS 2 types only: both generate sensor_msgs/msg/JointState.h.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "support/state_csv.hpp"
#include "process_util.hpp"
#include "robosync/transport/ros2.hpp"

namespace robosync::testing {

inline const fs::path kSource = ROBOSYNC_SOURCE_DIR;
inline constexpr double kPeriod = 0.002;


/// The three-arm demo swarm at 500 Hz, every step logged, with `extra` appended (the ros2 section).
inline fs::path ros2_swarm(const fs::path& dir, const std::string& name, int domain, double duration, const std::string& extra) {
  std::string text = slurp(kSource / "config/three-arms-pdplus.yaml");
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace("control_period: 0.001", "control_period: 0.002");
  replace("name: three-arms-pdplus", "name: " + unique_name(name));
  replace("duration: 10.0", "duration: " + std::to_string(duration));
  replace("log_every: 10", "log_every: 1");
  // The default lease (0.5 s): these tests are not about fault detection, and a short participant
  // lease makes Fast DDS 2.9.1 abort under load (docs/dds.md).
  text += "\ndds: {domain: " + std::to_string(domain) + ", lease: 0.5}\n";
  text += "runtime: {ready_timeout: 30, start_delay: 0.3}\n";
  text += extra;
  const fs::path f = dir / (name + ".yaml");
  std::ofstream(f) << text;
  return f;
}

/// The demo swarm's three agents, arm1..3, of swarm file `file`, writing into `out`.
inline std::vector<std::unique_ptr<Process>> start_agents(const fs::path& file, const fs::path& out) {
  std::vector<std::unique_ptr<Process>> agents;
  for (const std::string r : {"arm1", "arm2", "arm3"}) {
    agents.push_back(std::make_unique<Process>(
        ROBOSYNC_AGENT_BIN, std::vector<std::string>{"--swarm", file.string(), "--robot", r, "--out", out.string()},
        out / (r + ".log")));
  }
  return agents;
}

struct JointStateSample {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::string frame_id;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};

using test_support::read_csv;

inline bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }


/// Every sample a plain reader got of `robot`'s mirror (every 5th step of a 3 s run at 500 Hz)
/// is a row of the agent's own CSV, bit for bit (q, q̇ and τ), with the swarm file's joint names;
/// none was lost; the samples before the run show the arm at rest.
inline void expect_mirror_is_the_log(const std::vector<JointStateSample>& got, const fs::path& out, const std::string& robot,
                                     const std::string& ros_topic, const std::vector<std::string>& names) {
  const auto report = read_json(out / (robot + ".json"));
  // header.stamp is swarm time (the default ros2.stamp): the run began at the start in swarm time.
  const auto start = report["start_swarm_time_ns"].get<std::int64_t>();
  const auto published = report["ros2_mirror"]["publish_us"]["count"].get<std::size_t>();
  EXPECT_EQ(report["ros2_mirror"]["topic"], ros_topic);
  EXPECT_EQ(report["ros2_mirror"]["every"], 5);
  auto csv = read_csv(out / (robot + ".csv"));
  ASSERT_FALSE(csv["t"].empty());
  std::size_t during_run = 0, before_run = 0;
  for (const auto& s : got) {
    ASSERT_EQ(s.name, names);
    EXPECT_EQ(s.frame_id, "");
    ASSERT_EQ(s.position.size(), 2U);
    ASSERT_EQ(s.velocity.size(), 2U);
    ASSERT_EQ(s.effort.size(), 2U);
    ASSERT_LT(s.nanosec, 1'000'000'000U);
    const std::int64_t stamp = static_cast<std::int64_t>(s.sec) * 1'000'000'000 + s.nanosec;
    if (stamp < start) {  // at rest before the run: no torque yet
      ++before_run;
      EXPECT_EQ(s.effort, (std::vector<double>{0.0, 0.0}));
      continue;
    }
    ++during_run;
    // The CSV's t is the wake-up (µs resolution); the stamp is taken in the step right after it.
    const double t = static_cast<double>(stamp - start) * 1e-9;
    bool found = false;
    for (std::size_t row = 0; row < csv["t"].size() && !found; ++row) {
      if (csv["t"][row] > t + 1e-6 || csv["t"][row] < t - kPeriod) continue;
      found = same_bits(csv["q1"][row], s.position[0]) && same_bits(csv["q2"][row], s.position[1]) &&
              same_bits(csv["dq1"][row], s.velocity[0]) && same_bits(csv["dq2"][row], s.velocity[1]) &&
              same_bits(csv["tau1"][row], s.effort[0]) && same_bits(csv["tau2"][row], s.effort[1]);
    }
    EXPECT_TRUE(found) << "a sample at t = " << t << " s is no row of " << robot << ".csv: q = " << s.position[0] << ", "
                       << s.position[1];
  }
  EXPECT_GT(before_run, 0U) << "the mirror shows the arm at rest before the start";
  // Reliable, keep last 10, read every 5 ms at 100 Hz: nothing is lost on loopback.
  EXPECT_EQ(during_run, published) << got.size() << " samples in all";
  EXPECT_GE(published, 290U) << "3 s at every 5th of 500 Hz";
}

/// One transform of a /tf or /tf_static message as a plain reader decoded it.
struct TfSample {
  std::int64_t stamp_ns = 0;
  std::string parent, child;
  transport::ros2::Pose pose;
};

inline bool same_pose(const transport::ros2::Pose& a, const transport::ros2::Pose& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z) && same_bits(a.qx, b.qx) && same_bits(a.qy, b.qy) &&
         same_bits(a.qz, b.qz) && same_bits(a.qw, b.qw);
}

/// A turn by `a` about z, as the seed's planar joints turn, written out here (not robosync's code).
inline transport::ros2::Pose turn(double x, double y, double a) {
  return {x, y, 0.0, 0.0, 0.0, std::sin(a / 2.0), std::cos(a / 2.0)};
}

/// Every /tf message of `robot` in the run (2-link arm, lengths l1, l2) holds its two joints'
/// transforms, stamped like its JointState, equal bit for bit to the transforms of the q in a row
/// of its CSV; the tool composed from them is where the two-link forward kinematics puts it;
/// one message per mirror sample, none lost.
inline void expect_tf_is_the_log(const std::vector<TfSample>& moving, const fs::path& out, const std::string& robot, double l1,
                                 double l2) {
  const auto report = read_json(out / (robot + ".json"));
  EXPECT_TRUE(report["ros2_mirror"]["tf"].get<bool>());
  const auto start = report["start_swarm_time_ns"].get<std::int64_t>();
  auto csv = read_csv(out / (robot + ".csv"));
  std::map<std::int64_t, std::vector<TfSample>> by_stamp;
  for (const auto& s : moving) {
    if (s.child.rfind(robot + "/", 0) == 0 && s.stamp_ns >= start) by_stamp[s.stamp_ns].push_back(s);
  }
  std::size_t matched_rows = 0;
  double worst_tip = 0.0;
  for (const auto& [stamp, ts] : by_stamp) {
    ASSERT_EQ(ts.size(), 2U);
    EXPECT_EQ(ts[0].parent, robot + "/plane");
    EXPECT_EQ(ts[0].child, robot + "/link1");
    EXPECT_EQ(ts[1].parent, robot + "/link1");
    EXPECT_EQ(ts[1].child, robot + "/link2");
    const double t = static_cast<double>(stamp - start) * 1e-9;
    for (std::size_t row = 0; row < csv["t"].size(); ++row) {
      if (csv["t"][row] > t + 1e-6 || csv["t"][row] < t - kPeriod) continue;
      const double q1 = csv["q1"][row], q2 = csv["q2"][row];
      if (!same_pose(ts[0].pose, turn(0.0, 0.0, q1)) || !same_pose(ts[1].pose, turn(l1, 0.0, q2))) continue;
      ++matched_rows;
      // Composed in the plane from the message alone: the tool where the forward kinematics puts it.
      const double a1 = 2.0 * std::atan2(ts[0].pose.qz, ts[0].pose.qw), a2 = 2.0 * std::atan2(ts[1].pose.qz, ts[1].pose.qw);
      const double x = ts[1].pose.x * std::cos(a1) + l2 * std::cos(a1 + a2), y = ts[1].pose.x * std::sin(a1) + l2 * std::sin(a1 + a2);
      worst_tip = std::max(worst_tip, std::hypot(x - (l1 * std::cos(q1) + l2 * std::cos(q1 + q2)),
                                                 y - (l1 * std::sin(q1) + l2 * std::sin(q1 + q2))));
      break;
    }
  }
  const auto published = report["ros2_mirror"]["publish_us"]["count"].get<std::size_t>();
  EXPECT_EQ(matched_rows, by_stamp.size()) << "every /tf message of the run is a CSV row's q, bit for bit";
  EXPECT_EQ(by_stamp.size(), published) << "reliable, a reader that keeps all: none lost";
  EXPECT_GE(published, 290U);
  EXPECT_LT(worst_tip, 1e-12);
  std::printf("%zu /tf messages of %s in the run, each a row of its CSV; tool within %.1e m of the forward kinematics\n",
              by_stamp.size(), robot.c_str(), worst_tip);
}

}  // namespace robosync::testing
