// The swarm file's `ros2:` section and `robots[i].ros2` (docs/swarm-file.md, docs/ros2.md).
#include <gtest/gtest.h>

#include "loader_refusal.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::swarm {
namespace {

using test_support::BadCase;

const std::string kValid = R"(name: two-arms
control_period: 0.002
duration: 1.0
defaults:
  plant: {type: planar, plane: vertical, links: [{length: 0.5, mass: 2.0}, {length: 0.4, mass: 1.5}]}
  controller: {type: pdplus, kp: 100, kd: 20}
robots:
  - id: left
    initial: {q: [0.1, 0.2]}
  - id: right-arm
    initial: {q: [0.0, 0.0]}
    ros2: {joint_names: [r_shoulder, r_elbow]}
coupling: {topology: all-to-all, gain: 1.0}
trajectory: {type: sinusoid, amplitude: [0.5, 0.3], frequency: 0.25}
ros2:
  mirror: true
  joint_names: [shoulder, elbow]
  period: 0.01
)";

std::string edited(const std::string& from, const std::string& to) { return test_support::edited(kValid, from, to); }

TEST(Ros2Config, OffUnlessAsked) {
  const std::string without = kValid.substr(0, kValid.find("ros2:\n  mirror"));
  const SwarmSpec s = load_swarm_text(without, "valid.yaml");
  EXPECT_FALSE(s.ros2_mirror(0));
  EXPECT_FALSE(s.ros2_mirror(1));
  EXPECT_FALSE(s.ros2.desired_trajectory);
  EXPECT_EQ(s.ros2_joint_names(0), (std::vector<std::string>{"joint1", "joint2"}));
  EXPECT_EQ(s.ros2_mirror_every(), 1);
}

TEST(Ros2Config, TheSwarmsSettingsHoldWhereARobotSaysNothingElse) {
  const SwarmSpec s = load_swarm_text(kValid, "valid.yaml");
  EXPECT_TRUE(s.ros2_mirror(0));
  EXPECT_TRUE(s.ros2_mirror(1));
  EXPECT_EQ(s.ros2_joint_names(0), (std::vector<std::string>{"shoulder", "elbow"}));
  EXPECT_EQ(s.ros2_joint_names(1), (std::vector<std::string>{"r_shoulder", "r_elbow"}));
  EXPECT_EQ(s.ros2_mirror_every(), 5);  // 0.01 s at 0.002 s
  EXPECT_TRUE(s.ros2.realtime_stamp);  // header.stamp in swarm time (ROS time) by default

  const SwarmSpec off = load_swarm_text(edited("    initial: {q: [0.1, 0.2]}\n", "    initial: {q: [0.1, 0.2]}\n    ros2: {mirror: false}\n") +
                                            "  stamp: monotonic\n  desired_trajectory: true\n",
                                        "valid.yaml");
  EXPECT_FALSE(off.ros2_mirror(0));
  EXPECT_TRUE(off.ros2_mirror(1));
  EXPECT_FALSE(off.ros2.realtime_stamp);
  EXPECT_TRUE(off.ros2.desired_trajectory);
}

TEST(Ros2Config, FramesAreOnByDefaultAndABaseIsWhereTheFileSays) {
  const SwarmSpec s = load_swarm_text(kValid, "valid.yaml");
  EXPECT_TRUE(s.ros2.tf) << "robot_description, /tf_static and /tf with the mirror";
  EXPECT_FALSE(s.robots[0].base.has_value());
  const SwarmSpec placed = load_swarm_text(edited("    initial: {q: [0.1, 0.2]}\n",
                                                  "    initial: {q: [0.1, 0.2]}\n    base: {x: 1.5, yaw: -0.5}\n") +
                                               "  tf: false\n",
                                           "valid.yaml");
  EXPECT_FALSE(placed.ros2.tf);
  ASSERT_TRUE(placed.robots[0].base.has_value());
  EXPECT_EQ(placed.robots[0].base->x, 1.5);
  EXPECT_EQ(placed.robots[0].base->y, 0.0);
  EXPECT_EQ(placed.robots[0].base->yaw, -0.5);
  EXPECT_FALSE(placed.robots[1].base.has_value());
}

class Ros2ConfigRefusal : public ::testing::TestWithParam<BadCase> {};

TEST_P(Ros2ConfigRefusal, NamesLineKeyAndReason) {
  const auto& c = GetParam();
  test_support::expect_refused_as(edited(c.from, c.to), c);
}

INSTANTIATE_TEST_SUITE_P(
    BadFiles, Ros2ConfigRefusal,
    ::testing::Values(
        BadCase{"UnknownKey", "  period: 0.01\n", "  rate: 100\n", 18, "ros2.rate", "unknown key"},
        BadCase{"UnknownRobotKey", "{joint_names: [r_shoulder", "{names: [r_shoulder", 12, "robots[1].ros2.names", "unknown key"},
        BadCase{"TooFewNames", "joint_names: [shoulder, elbow]", "joint_names: [shoulder]", 17, "ros2.joint_names",
                "expected 2 joint names"},
        BadCase{"DuplicateName", "[r_shoulder, r_elbow]", "[r_elbow, r_elbow]", 12, "robots[1].ros2.joint_names[1]",
                "duplicate joint name"},
        BadCase{"EmptyName", "[shoulder, elbow]", "[shoulder, '']", 17, "ros2.joint_names[1]", "1 to 255 characters"},
        BadCase{"PeriodBelowControlPeriod", "period: 0.01", "period: 0.001", 18, "ros2.period", "out of range"},
        BadCase{"BadStamp", "  period: 0.01\n", "  stamp: ros\n", 18, "ros2.stamp", "swarm, realtime, monotonic"},
        BadCase{"MirrorNotBoolean", "mirror: true", "mirror: yes please", 16, "ros2.mirror", "true or false"},
        BadCase{"SwarmNameNotARos2Name", "name: two-arms", "name: two--arms", 1, "name", "'two__arms' as a ROS 2 name, which contains a repeated '_'"},
        BadCase{"RobotIdNotARos2Name", "  - id: left\n", "  - id: left-\n", 8, "robots[0].id", "ends with '_'"},
        BadCase{"TfNotBoolean", "  period: 0.01\n", "  tf: on the wire\n", 18, "ros2.tf", "true or false"},
        BadCase{"BaseNotAMap", "    initial: {q: [0.1, 0.2]}\n", "    initial: {q: [0.1, 0.2]}\n    base: [1, 2]\n", 10,
                "robots[0].base", "expected {x: metres, y: metres, yaw: radians}"},
        BadCase{"BaseUnknownKey", "    initial: {q: [0.1, 0.2]}\n", "    initial: {q: [0.1, 0.2]}\n    base: {x: 1, z: 2}\n", 10,
                "robots[0].base.z", "unknown key"},
        BadCase{"BaseNotANumber", "    initial: {q: [0.1, 0.2]}\n", "    initial: {q: [0.1, 0.2]}\n    base: {y: north}\n", 10,
                "robots[0].base.y", "expected a number"},
        BadCase{"TwoRobotsOnOneTopic", "  - id: left\n", "  - id: right_arm\n", 10, "robots[1].id", "same ROS 2 name"}),
    [](const auto& param_info) { return param_info.param.name; });

TEST(Ros2Config, ANameRos2RefusesIsFineWhenNothingGoesToRos2) {
  std::string text = edited("name: two-arms", "name: two--arms");
  text = text.substr(0, text.find("ros2:\n  mirror"));
  EXPECT_NO_THROW((void)load_swarm_text(text, "valid.yaml"));
}

TEST(Ros2Config, ADesiredTrajectoryNeedsAJointSpaceSwarm) {
  const std::string task = R"(name: task
control_period: 0.002
duration: 1.0
defaults:
  plant: {type: planar, plane: vertical, links: [{length: 0.5, mass: 2.0}, {length: 0.4, mass: 1.5}]}
  controller: {type: optimal_torque, kp: 50, kv: 10}
robots:
  - {id: a, initial: {q: [0.3, 0.6]}}
  - {id: b, initial: {q: [0.2, 0.7]}}
coupling: {space: task, topology: all-to-all, gain: 1.0}
trajectory: {type: hold, start: [0.5, 0.3]}
ros2: {desired_trajectory: true}
)";
  test_support::expect_refused_as(task, BadCase{"", "", "", 12, "ros2.desired_trajectory", "joint-space swarm"});
}

}  // namespace
}  // namespace robosync::swarm
