// `plant.hardware`, `plant.robot_process` and `plant.ros2_control` (docs/hardware.md): what the
// loader accepts and fills in, what it refuses (file, line, key, reason), and what `robosync
// sim` makes of an external arm's measurement delay.
#include <gtest/gtest.h>

#include <cmath>

#include "loader_refusal.hpp"
#include "robosync/swarm/simulation.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::swarm {
namespace {

const std::string kValid = R"(name: hw-swarm
control_period: 0.001
duration: 1.0
defaults:
  plant:
    type: planar
    plane: vertical
    links:
      - {length: 0.5, mass: 2.0}
      - {length: 0.4, mass: 1.5}
  controller: {type: pdplus, kp: [100, 100], kd: 20}
  initial: {q: [0.1, 0.2]}
robots:
  - id: arm1
  - id: arm-2
    plant:
      type: planar
      plane: vertical
      links:
        - {length: 0.5, mass: 2.0}
        - {length: 0.4, mass: 1.5}
      hardware: ros2_control
      robot_process: true
      ros2_control:
        joints: [elbow_b, shoulder_a]
        measurement_timeout: 0.005
        measurement_delay: 0.002
coupling: {topology: all-to-all, gain: 1.0}
trajectory: {type: sinusoid, amplitude: [0.5, 0.3], frequency: 0.25}
)";

std::string edit(const std::string& from, const std::string& to) { return test_support::edited(kValid, from, to); }

TEST(HardwareConfig, TheDefaultIsSimAndRos2ControlFillsInItsTopicsAndJoints) {
  const SwarmSpec s = load_swarm_text(kValid, "hw.yaml");
  EXPECT_EQ(s.robots[0].plant.hardware, "sim");
  EXPECT_FALSE(s.robots[0].plant.external());
  EXPECT_DOUBLE_EQ(s.sim_measurement_delay_s(0), 0.0);
  const auto& p = s.robots[1].plant;
  EXPECT_EQ(p.hardware, "ros2_control");
  EXPECT_TRUE(p.robot_process);
  const auto rc = s.ros2_control(1);
  // A controller_manager in the robot's namespace ('-' is '_' in ROS 2 names).
  EXPECT_EQ(rc.joint_states, "/arm_2/joint_states");
  EXPECT_EQ(rc.commands, "/arm_2/forward_effort_controller/commands");
  EXPECT_EQ(rc.joints, (std::vector<std::string>{"elbow_b", "shoulder_a"}));
  EXPECT_EQ(rc.command_interface, "effort");
  EXPECT_DOUBLE_EQ(rc.measurement_timeout_s, 0.005);
  EXPECT_DOUBLE_EQ(s.sim_measurement_delay_s(1), 0.002);
  // Without joints: the robot's ROS 2 joint names; without a delay: one control period.
  const SwarmSpec d = load_swarm_text(edit("        joints: [elbow_b, shoulder_a]\n        measurement_timeout: 0.005\n"
                                           "        measurement_delay: 0.002\n",
                                           "        commands: /x/cmd\n"),
                                      "hw.yaml");
  EXPECT_EQ(d.ros2_control(1).joints, (std::vector<std::string>{"joint1", "joint2"}));
  EXPECT_EQ(d.ros2_control(1).commands, "/x/cmd");
  EXPECT_DOUBLE_EQ(d.sim_measurement_delay_s(1), 0.001);
}

using test_support::BadCase;
class HardwareConfigRefuses : public ::testing::TestWithParam<BadCase> {};

TEST_P(HardwareConfigRefuses, WithFileLineKeyAndReason) {
  test_support::expect_refused_as(edit(GetParam().from, GetParam().to), GetParam());
}

INSTANTIATE_TEST_SUITE_P(
    Files, HardwareConfigRefuses,
    ::testing::Values(
        BadCase{"JointCount", "joints: [elbow_b, shoulder_a]", "joints: [a, b, c]", 25, "robots[1].plant.ros2_control.joints",
                "the hardware has 3 joints but the plant model has 2: model and hardware must agree"},
        BadCase{"DuplicateJoint", "joints: [elbow_b, shoulder_a]", "joints: [a, a]", 25, "robots[1].plant.ros2_control.joints[1]",
                "duplicate joint name 'a'"},
        BadCase{"UnknownHardware", "hardware: ros2_control", "hardware: ethercat", 22, "robots[1].plant.hardware",
                "is not one of: sim, ros2_control"},
        BadCase{"PositionInterface", "measurement_delay: 0.002", "command_interface: position", 27,
                "robots[1].plant.ros2_control.command_interface", "robosync's controllers compute joint effort"},
        BadCase{"TimeoutUnderTwoPeriods", "measurement_timeout: 0.005", "measurement_timeout: 0.0015", 26,
                "robots[1].plant.ros2_control.measurement_timeout", "under two control periods"},
        BadCase{"RelativeTopic", "measurement_delay: 0.002", "joint_states: joint_states", 27,
                "robots[1].plant.ros2_control.joint_states", "not an absolute ROS 2 topic"},
        BadCase{"BadToken", "measurement_delay: 0.002", "commands: /arm/9cmd", 27, "robots[1].plant.ros2_control.commands",
                "'9cmd'"},
        BadCase{"MisspeltKey", "measurement_delay: 0.002", "measurement_dealy: 0.002", 27,
                "robots[1].plant.ros2_control.measurement_dealy", "unknown key"},
        BadCase{"RobotProcessOnSim", "    type: planar\n    plane: vertical\n    links:", "    type: planar\n    robot_process: true\n    plane: vertical\n    links:",
                7, "defaults.plant.robot_process", "only for hardware: ros2_control"},
        BadCase{"Ros2ControlOnSim", "      hardware: ros2_control\n", "", 24, "robots[1].plant.ros2_control",
                "only for hardware: ros2_control"}),
    [](const auto& param_info) { return param_info.param.name; });

TEST(HardwareConfig, TheDriversTopicCannotBeTheAgentsOwnMirror) {
  std::string text = edit("measurement_delay: 0.002", "joint_states: /hw_swarm/arm_2/joint_states");
  text += "ros2: {mirror: true}\n";
  test_support::expect_refused_as(text, {"", "", "", 27, "robots[1].plant.ros2_control.joint_states",
                                         "also this robot's ROS 2 mirror topic"});
}

/// One sim of kValid with arm-2's modeled delay `delay` (s); the swarm's summary.
SimResult sim_with_delay(const std::string& delay) {
  SwarmSpec s = load_swarm_text(edit("measurement_delay: 0.002", "measurement_delay: " + delay), "hw.yaml");
  s.duration_s = 3.0;
  return run_simulation(s, SimOptions{});
}

TEST(HardwareConfig, SimModelsTheDelayOfAnExternalArmsMeasurementAndWhatItCosts) {
  // Without delay the external arm is simulated exactly like a sim one: the same numbers.
  SwarmSpec plain = load_swarm_text(edit("      hardware: ros2_control\n      robot_process: true\n      ros2_control:\n"
                                         "        joints: [elbow_b, shoulder_a]\n        measurement_timeout: 0.005\n"
                                         "        measurement_delay: 0.002\n",
                                         ""),
                                    "hw.yaml");
  plain.duration_s = 3.0;
  const SimResult none = run_simulation(plain, SimOptions{});
  const SimResult zero = sim_with_delay("0");
  ASSERT_EQ(none.robots.size(), 2U);
  EXPECT_EQ(zero.robots[1].tracking.rms(), none.robots[1].tracking.rms());
  EXPECT_EQ(zero.robots[1].sync.final, none.robots[1].sync.final);
  // A delayed measurement costs tracking, more the longer the delay.
  const SimResult small = sim_with_delay("0.002");
  const SimResult large = sim_with_delay("0.008");
  EXPECT_GT(small.robots[1].tracking.rms(), zero.robots[1].tracking.rms());
  EXPECT_GT(large.robots[1].tracking.rms(), small.robots[1].tracking.rms());
  EXPECT_DOUBLE_EQ(large.robots[1].measurement_delay_s, 0.008);
  EXPECT_LT(zero.robots[0].measurement_delay_s, 0.0);  // arm1 is simulated: no delay modeled
}

}  // namespace
}  // namespace robosync::swarm
