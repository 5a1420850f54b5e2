// The swarm file's `limits:` (the safe-stop envelope) and `agent.sample_bounds`, and what they
// do in a run: a robot driven out of its limits stops itself and the summary says so.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "loader_refusal.hpp"
#include "robosync/swarm/simulation.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::swarm {
namespace {

const std::string kValid = R"(name: limits-swarm
control_period: 0.002
duration: 2.0
defaults:
  plant:
    type: planar
    plane: vertical
    links:
      - {length: 0.5, mass: 2.0}
      - {length: 0.4, mass: 1.5}
  controller: {type: pdplus, kp: [100, 100], kd: 20}
  initial: {q: [0.1, 0.2]}
  limits: {q_min: -2.0, q_max: [2.0, 2.5], qd_max: 5.0}
robots:
  - id: arm1
  - id: arm2
    limits: {q_max: .inf}
agent:
  sample_bounds: {position: 10, velocity: 100}
coupling: {topology: all-to-all, gain: 1.0}
trajectory: {type: sinusoid, amplitude: [0.5, 0.3], frequency: 0.25}
)";

std::string edit(const std::string& from, const std::string& to) { return test_support::edited(kValid, from, to); }

TEST(SwarmLimits, DefaultsApplyAndARobotsOwnSectionReplacesThem) {
  const SwarmSpec s = load_swarm_text(kValid, "limits.yaml");

  const auto& a = s.robots[0].limits;
  EXPECT_EQ(a.q_min, Eigen::Vector2d(-2.0, -2.0));
  EXPECT_EQ(a.q_max, Eigen::Vector2d(2.0, 2.5));
  EXPECT_EQ(a.qd_max, Eigen::Vector2d(5.0, 5.0));
  const auto& b = s.robots[1].limits;  // replaced as a whole, not merged
  EXPECT_EQ(b.q_min.size(), 0);
  EXPECT_TRUE(std::isinf(b.q_max[0]));
  EXPECT_EQ(b.qd_max.size(), 0);
  EXPECT_DOUBLE_EQ(s.agent.sample_bounds.position, 10.0);
  EXPECT_DOUBLE_EQ(s.agent.sample_bounds.velocity, 100.0);
  EXPECT_DOUBLE_EQ(s.agent.sample_bounds.acceleration, agent::SampleBounds{}.acceleration);
}

using test_support::BadCase;
class SwarmLimitsRefuses : public ::testing::TestWithParam<BadCase> {};

TEST_P(SwarmLimitsRefuses, ABadLimitWithFileLineKeyAndReason) {
  test_support::expect_refused_as(edit(GetParam().from, GetParam().to), GetParam());
}

INSTANTIATE_TEST_SUITE_P(
    Files, SwarmLimitsRefuses,
    ::testing::Values(
        BadCase{"MinAboveMax", "q_min: -2.0", "q_min: [-2.0, 3.0]", 13, "defaults.limits.q_min[1]", "must be below q_max[1]"},
        BadCase{"WrongLength", "q_max: [2.0, 2.5]", "q_max: [2.0, 2.5, 3]", 13, "defaults.limits.q_max",
                "expected 2 numbers (one per joint)"},
        BadCase{"ZeroVelocityLimit", "qd_max: 5.0", "qd_max: 0", 13, "defaults.limits.qd_max[0]", "must be > 0"},
        BadCase{"NotANumber", "qd_max: 5.0", "qd_max: fast", 13, "defaults.limits.qd_max", "expected a number, got 'fast'"},
        BadCase{"NaN", "qd_max: 5.0", "qd_max: .nan", 13, "defaults.limits.qd_max", "NaN"},
        BadCase{"MisspeltKey", "qd_max: 5.0", "qdmax: 5.0", 13, "defaults.limits.qdmax", "unknown key"},
        BadCase{"Empty", "    limits: {q_max: .inf}", "    limits: {}", 17, "robots[1].limits", "give at least one"},
        BadCase{"InitialOutside", "initial: {q: [0.1, 0.2]}", "initial: {q: [0.1, 2.7]}", 12, "defaults.initial.q[1]",
                "outside defaults.limits"},
        BadCase{"SampleBoundZero", "position: 10", "position: 0", 19, "agent.sample_bounds.position", "out of range"},
        BadCase{"SampleBoundMisspelt", "position: 10", "pos: 10", 19, "agent.sample_bounds.pos", "unknown key"}),
    [](const auto& param_info) { return param_info.param.name; });

TEST(SwarmLimits, ARobotDrivenOutOfItsLimitsStopsItselfAndTheSummarySaysSo) {
  // arm1's q_max on joint 1 is below where the trajectory takes it (0.1 + 0.5 sin): it stops
  // there and holds at rest; arm2 (no q_max) runs on. The run is not a converged one.
  const std::string text = edit("q_max: [2.0, 2.5]", "q_max: [0.3, 2.5]");
  const SwarmSpec spec = load_swarm_text(text, "limits.yaml");
  const auto out = std::filesystem::temp_directory_path() / ("robosync-limits-" + std::to_string(::getpid()));
  SimOptions opt;
  opt.out_dir = out;
  opt.plots = false;
  std::filesystem::create_directories(out);

  const SimResult r = run_simulation(spec, opt);

  const auto& stop = r.robots[0].safe_stop;
  ASSERT_TRUE(stop.tripped());
  EXPECT_EQ(stop.reason, agent::SafeStopReason::JointLimit);
  EXPECT_EQ(stop.joint, 0);
  EXPECT_GT(stop.value, 0.3);
  EXPECT_FALSE(r.robots[1].safe_stop.tripped());
  const auto s = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  EXPECT_FALSE(s["converged"].get<bool>());
  ASSERT_EQ(s["safe_stops"].size(), 1U);
  EXPECT_EQ(s["safe_stops"][0]["robot"], "arm1");
  EXPECT_EQ(s["safe_stops"][0]["reason"], "joint_limit");
  EXPECT_EQ(s["robots"]["arm1"]["safe_stop"]["joint"], 1);
  EXPECT_FALSE(s["robots"]["arm2"]["safe_stop"]["tripped"].get<bool>());
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace robosync::swarm
