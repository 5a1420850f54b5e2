// Task-space swarms in the swarm file, the simulation and the run outputs (docs/task-space.md).

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "loader_refusal.hpp"
#include "robosync/swarm/run_outputs.hpp"
#include "robosync/swarm/simulation.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::swarm {
namespace {

// A SCARA and a redundant arm coupled on their end-effectors; each bad case edits one line.
const std::string kTask = R"(name: task-swarm
control_period: 0.001
duration: 1.5
robots:
  - id: scara
    plant: {type: seed_b_scara}
    controller: {type: optimal_torque, kp: 900, kv: 60}
    initial: {q: [0.0, 1.6]}
  - id: red
    plant: {type: seed_c_redundant}
    controller: {type: optimal_torque, kp: 900, kv: 60, tau_max: [200, 50, 10], null_space: {ks0: 0, ks1: 0.0001, k0: 20}}
    initial: {q: [-1.19, 2.045, 0.345]}
coupling: {space: task, topology: all-to-all, gain: 0.5}
trajectory: {type: line, start: [0.30, 0.10], goal: [0.25, -0.05], max_speed: 0.2, accel_time: 0.3}
)";

std::string edit(const std::string& from, const std::string& to) { return test_support::edited(kTask, from, to); }

TEST(TaskSpaceSwarm, LoadsMixedArmsWithTheirControllersAndALine) {
  const SwarmSpec s = load_swarm_text(kTask, "task.yaml");
  EXPECT_TRUE(s.task_space());
  EXPECT_EQ(s.dim(), 2);
  EXPECT_STREQ(s.units(), "m");
  EXPECT_EQ(s.robots[0].dof(), 2);
  EXPECT_EQ(s.robots[1].dof(), 3);
  const auto& o = s.robots[1].controller.optimal;
  EXPECT_EQ(o.kp, control::Vector2(900, 900));
  EXPECT_EQ(o.tau_max, Eigen::Vector3d(200, 50, 10));
  ASSERT_TRUE(o.null_space.has_value());
  EXPECT_DOUBLE_EQ(o.null_space->ks1, 1e-4);
  EXPECT_FALSE(s.robots[0].controller.optimal.null_space.has_value());
  EXPECT_EQ(s.trajectory.type, "line");
  EXPECT_EQ(make_coupling_graph(s).dof(), 2);
  EXPECT_EQ(make_tracker(s.robots[1], s.coupling.space)->dim(), 2);
  EXPECT_EQ(make_tracker(s.robots[1], s.coupling.space)->dof(), 3);
  // The coordinator sends the line to the agents as YAML: it must come back the same.
  const TrajectorySpec back = parse_trajectory_yaml(trajectory_to_yaml(s.trajectory), s.coupling.space, 2, "cmd");
  EXPECT_EQ(back.start, s.trajectory.start);
  EXPECT_EQ(back.goal, s.trajectory.goal);
  EXPECT_EQ(back.max_speed, s.trajectory.max_speed);
  EXPECT_EQ(back.accel_time, s.trajectory.accel_time);
}

using test_support::BadCase;

class TaskSpaceSwarmRefuses : public ::testing::TestWithParam<BadCase> {};

TEST_P(TaskSpaceSwarmRefuses, ABadFileWithLineKeyAndReason) {
  test_support::expect_refused_as(edit(GetParam().from, GetParam().to), GetParam());
}

INSTANTIATE_TEST_SUITE_P(
    Files, TaskSpaceSwarmRefuses,
    ::testing::Values(
        BadCase{"JointControllerInTaskSpace", "{type: optimal_torque, kp: 900, kv: 60}", "{type: pdplus, kp: 1, kd: 1}",
                7, "robots[0].controller.type", "'pdplus' tracks joint angles, but coupling.space is task"},
        BadCase{"SlidingModeInTaskSpace", "{type: optimal_torque, kp: 900, kv: 60}", "{type: sliding_mode}", 7,
                "robots[0].controller.type", "needs a task-space controller (optimal_torque)"},
        BadCase{"OptimalTorqueInJointSpace", "space: task", "space: joint", 7, "robots[0].controller.type",
                "optimal_torque tracks the end-effector, but the swarm couples joint angles"},
        BadCase{"UnknownSpace", "space: task", "space: cartesian", 13, "coupling.space",
                "'cartesian' is not one of: joint, task"},
        BadCase{"NegativeKp", "kp: 900, kv: 60}", "kp: [900, -1], kv: 60}", 7, "robots[0].controller.kp",
                "task coordinate 2 has -1 (need > 0)"},
        BadCase{"UnknownKey", "kp: 900, kv: 60}", "kp: 900, kd: 60}", 7, "robots[0].controller.kd", "unknown key"},
        BadCase{"TauMaxPerJoint", "tau_max: [200, 50, 10]", "tau_max: [200, 50]", 11, "robots[1].controller.tau_max",
                "expected 3 numbers (one per joint), got 2"},
        BadCase{"NullSpaceThresholdsInOrder", "ks0: 0, ks1: 0.0001", "ks0: 0.01, ks1: 0.0001", 11,
                "robots[1].controller.null_space", "must exceed ks0"},
        BadCase{"GainPerTaskCoordinate", "gain: 0.5", "gain: [0.5, 0.5, 0.5]", 13, "coupling.gain",
                "expected 2 numbers (one per task coordinate), got 3"},
        BadCase{"LineInThePlane", "start: [0.30, 0.10]", "start: [0.30, 0.10, 0.0]", 14, "trajectory.start",
                "expected 2 numbers (one per task coordinate)"},
        BadCase{"LineNeedsASpeed", "max_speed: 0.2", "max_speed: 0", 14, "trajectory.max_speed", "out of range"}),
    [](const auto& param_info) { return param_info.param.name; });

TEST(TaskSpaceSwarm, ALineIsRefusedInJointSpace) {
  try {
    (void)parse_trajectory_yaml("{type: line, start: [0, 0], goal: [1, 0], max_speed: 1, accel_time: 0.1}",
                                control::CouplingSpace::Joint, 2, "cmd");
    FAIL() << "accepted";
  } catch (const SwarmFileError& e) {
    EXPECT_EQ(e.key(), "trajectory.type");
    EXPECT_NE(e.reason().find("needs coupling.space: task"), std::string::npos) << e.what();
  }
}

TEST(TaskSpaceSwarm, AMixedSwarmSynchronizesItsEndEffectorsAndLogsX) {
  const SwarmSpec s = load_swarm_text(kTask, "task.yaml");
  const auto out = std::filesystem::temp_directory_path() / ("robosync-task-" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  SimOptions opt;
  opt.out_dir = out;
  opt.plots = false;
  const SimResult r = run_simulation(s, opt);

  ASSERT_FALSE(r.diverged);
  // The end-effectors start 15.5 cm apart and 5.8–9.7 cm off x_d(0); after 1.5 s (the line
  // ends at 1.09 s) they coincide and sit on the goal, in metres.
  for (const auto& rr : r.robots) {
    EXPECT_GT(rr.sync.max, 0.15) << rr.id;
    EXPECT_LT(rr.sync.final, 1e-6) << rr.id;
    EXPECT_LT(rr.tracking.final, 1e-6) << rr.id;
    EXPECT_EQ(rr.counters.dropped_dimension, 0U) << rr.id;
    EXPECT_GT(rr.counters.samples_accepted, 1400U) << rr.id;
  }

  std::ifstream in(out / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["units"], "m");
  EXPECT_EQ(summary["coupling_space"], "task");

  // The CSV keeps the joint columns and adds x, x_d, x_r; launch's reader gets x back.
  const StateLog red = read_state_csv(out / "red.csv", 3);
  const StateLog scara = read_state_csv(out / "scara.csv", 2);
  ASSERT_TRUE(red.task_space());
  ASSERT_EQ(red.x.size(), 1501U);
  EXPECT_EQ(red.q.front().size(), 3);
  EXPECT_TRUE(std::isnan(red.qdes.front()[0]));  // no joint-space reference exists
  EXPECT_NEAR((red.x.back() - scara.x.back()).norm(), r.robots[1].sync.final, 1e-12);
  EXPECT_NEAR((red.x.back() - red.xdes.back()).norm(), red.tracking_error.back(), 1e-12);
  EXPECT_NEAR(red.xdes.back()[0], 0.25, 1e-12);
  EXPECT_NEAR(red.xdes.back()[1], -0.05, 1e-12);
  std::filesystem::remove_all(out);
}

TEST(TaskSpaceSwarm, AJointSpaceCsvReadsBackWithoutX) {
  const auto file = std::filesystem::temp_directory_path() / ("robosync-joint-" + std::to_string(::getpid()) + ".csv");
  {
    StateCsv csv(file, 2);
    const Eigen::Vector2d v(0.1, 0.2);
    csv.row(0.0, v, v, v, v, v, v, v, 0.5, 0.25, 0);
  }
  const StateLog log = read_state_csv(file, 2);
  EXPECT_FALSE(log.task_space());
  EXPECT_EQ(log.qdes.at(0), Eigen::Vector2d(0.1, 0.2));
  EXPECT_EQ(log.tracking_error.at(0), 0.25);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace robosync::swarm
