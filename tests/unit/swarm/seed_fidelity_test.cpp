// What a run's rows and a mixed swarm's samples mean, against the plant model (issue: seed
// fidelity): a CSV row is one instant; a sliding-mode arm reports the acceleration its arm has;
// a zero coupling gain leaves a joint uncoupled.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "robosync/agent/agent.hpp"
#include "robosync/plants/simulator.hpp"
#include "robosync/swarm/simulation.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/transport/sim_transport.hpp"
#include "support/state_csv.hpp"

namespace robosync::swarm {
namespace {

namespace fs = std::filesystem;

// Two seed-B SCARA arms in one joint-space swarm: one under seed B's sliding mode, one under
// PD+, starting apart so the coupling and the sliding mode's reaching phase both act.
const std::string kMixed = R"(name: mixed-controllers
control_period: 0.001
duration: 1.0
defaults:
  plant: {type: seed_b_scara}
robots:
  - id: smc
    controller: {type: sliding_mode, dead_band_width: 0.0005}
    initial: {q: [0.1, -0.1]}
  - id: pd
    controller: {type: pdplus, kp: 100, kd: 20}
    initial: {q: [-0.1, 0.05]}
coupling: {topology: all-to-all, gain: 0.2}
trajectory: {type: quintic, start: [0, 0], goal: [1.0, 0.5], move_time: 2.0}
)";

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("robosync-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

Vector row_vector(const std::map<std::string, std::vector<double>>& csv, const std::string& col, int n, std::size_t k) {
  Vector v(n);
  for (int j = 0; j < n; ++j) v[j] = csv.at(col + std::to_string(j + 1)).at(k);
  return v;
}

TEST(RunOutputs, ARowsAccelerationFollowsFromItsOwnStateAndTorque) {
  // Arrange: both controllers, so a switching command (sliding mode) and a smooth one (PD+).
  const SwarmSpec spec = load_swarm_text(kMixed, "mixed.yaml");
  const fs::path out = temp_dir("rows");
  SimOptions options;
  options.out_dir = out;
  options.plots = false;

  // Act
  (void)run_simulation(spec, options);

  // Assert: every row's q̈ is M⁻¹(τ − C q̇ − g − B q̇) at the row's own q, q̇ and τ (the CSV's
  // 17 significant digits round-trip, so only the model's own rounding is left).
  for (const auto& robot : spec.robots) {
    const auto csv = test_support::read_csv(out / (robot.id + ".csv"));
    const auto model = make_plant(robot.plant);
    plants::DynamicsWorkspace ws(2);
    Vector qdd(2);
    const std::size_t rows = csv.at("t").size();
    ASSERT_GT(rows, 900u) << robot.id;
    double worst = 0.0;
    for (std::size_t k = 0; k < rows; ++k) {
      const Vector u = row_vector(csv, "tau", 2, k).cwiseQuotient(model->input_gain());
      plants::forward_dynamics(*model, row_vector(csv, "q", 2, k), row_vector(csv, "dq", 2, k), u, qdd, ws);
      const Vector logged = row_vector(csv, "ddq", 2, k);
      worst = std::max(worst, (qdd - logged).cwiseAbs().maxCoeff() / (1.0 + logged.cwiseAbs().maxCoeff()));
    }
    EXPECT_LT(worst, 1e-9) << robot.id;
  }
  fs::remove_all(out);
}

TEST(MixedControllers, APdPlusArmCoupledToASlidingModeArmGetsTheAccelerationThatArmHas) {
  // Arrange: the two agents, their arms and an ideal network, stepped as robosync sim steps them;
  // no peer prediction, so the PD+ agent couples to the sample exactly as it was sent.
  SwarmSpec spec = load_swarm_text(kMixed, "mixed.yaml");
  spec.agent.peer_prediction = agent::PeerPrediction::None;
  transport::SimNetwork net(spec.seed, spec.network.lease_s, transport::LinkImpairment{});
  transport::ManualClock clock;
  const auto trajectory = make_trajectory(spec.trajectory, 2);
  struct Arm {
    std::unique_ptr<transport::Transport> endpoint;
    std::unique_ptr<plants::PlantSimulator> plant;
    std::unique_ptr<agent::Agent> agent;
    Vector u = Vector::Zero(2);
  };
  Arm arms[2];
  for (int i = 0; i < 2; ++i) {
    const RobotSpec& r = spec.robots[static_cast<std::size_t>(i)];
    const std::string peer = spec.robots[static_cast<std::size_t>(1 - i)].id;
    arms[i].endpoint = net.connect(r.id, {peer});
    arms[i].plant = std::make_unique<plants::PlantSimulator>(make_plant(r.plant), plants::JointState{r.q0, r.qd0});
    arms[i].agent = std::make_unique<agent::Agent>(clock, *arms[i].endpoint, make_tracker(r, spec.coupling.space),
                                                   std::vector<Vector>{Vector::Constant(2, 0.2)}, spec.agent,
                                                   trajectory->clone(), 0);
  }
  const auto smc_model = make_plant(spec.robots[0].plant);
  plants::DynamicsWorkspace ws(2);
  control::TrajectorySample truth = trajectory->make_sample();
  transport::DesiredMessage desired;
  Vector smc_true_qdd = Vector::Zero(2);  // the sliding-mode arm's q̈ under its last command
  double worst = 0.0, largest = 0.0;
  int compared = 0;
  const transport::TimeNs period = transport::from_seconds(spec.control_period_s);

  // Act + Assert, step by step: what the PD+ agent couples to is what the other arm does.
  for (long k = 0; k <= 1000; ++k) {
    clock.set(k * period);
    trajectory->evaluate(transport::to_seconds(k * period), truth);
    desired.sequence = static_cast<std::uint64_t>(k + 1);
    desired.source_time = k * period;
    desired.q = truth.pos;
    desired.qd = truth.vel;
    desired.qdd = truth.acc;
    net.coordinator().publish_desired(desired);
    net.deliver_until(k * period);
    for (auto& a : arms) {
      const auto& s = a.plant->state();
      ASSERT_EQ(a.agent->step(agent::Measurement{&s.q, &s.qd, &a.plant->acceleration()}, a.u), agent::StepStatus::Ok) << k;
    }
    if (const Vector* got = arms[1].agent->peer_acceleration(0); got != nullptr && k > 0) {
      worst = std::max(worst, (*got - smc_true_qdd).cwiseAbs().maxCoeff());
      largest = std::max(largest, smc_true_qdd.cwiseAbs().maxCoeff());
      ++compared;
    }
    const auto& smc = arms[0].plant->state();
    plants::forward_dynamics(*smc_model, smc.q, smc.qd, arms[0].u, smc_true_qdd, ws);
    for (auto& a : arms) a.plant->advance(a.u, spec.control_period_s);
  }

  // The sample a step uses is the previous step's: its q̈ is the arm's under that step's command.
  EXPECT_GT(compared, 900);
  EXPECT_GT(largest, 1.0);  // the arm really accelerates: the comparison is not of zeros
  EXPECT_LT(worst, 1e-9 * (1.0 + largest));
}

TEST(MixedControllers, ASlidingModeAndAPdPlusArmSynchronize) {
  SwarmSpec spec = load_swarm_text(kMixed, "mixed.yaml");
  spec.duration_s = 4.0;
  const SimResult r = run_simulation(spec, {});
  ASSERT_FALSE(r.diverged);
  for (const auto& robot : r.robots) EXPECT_FALSE(robot.safe_stop.tripped()) << robot.id;
  // Started 0.2 rad apart; at rest on the goal after the move, synchronized well within that.
  EXPECT_LT(r.max_final_sync_error, 0.02);
}

TEST(SwarmCoupling, ASwarmCoupledOnOneJointSynchronizesThatJointOnly) {
  // Arrange: K_ij = diag(2, 0): joint 1 coupled, joint 2 left to track q_d alone (seed A's
  // semi-definite gain).
  const std::string text = R"(name: one-joint
control_period: 0.001
duration: 1.0
defaults:
  plant: {type: planar, plane: vertical, links: [{length: 0.5, mass: 2.0}, {length: 0.4, mass: 1.5}]}
  controller: {type: pdplus, kp: 100, kd: 20}
robots:
  - {id: a, initial: {q: [0.4, -0.3]}}
  - {id: b, initial: {q: [-0.5, 0.6]}}
coupling: {topology: all-to-all, gain: [2.0, 0.0]}
trajectory: {type: sinusoid, amplitude: [0.5, 0.3], frequency: 0.25}
)";
  const SwarmSpec spec = load_swarm_text(text, "one-joint.yaml");
  const fs::path out = temp_dir("one-joint");
  SimOptions options;
  options.out_dir = out;
  options.plots = false;

  // Act
  const SimResult r = run_simulation(spec, options);

  // Assert: joint 2's reference is q_d itself at every row; joint 1's is pulled toward the peer.
  ASSERT_FALSE(r.diverged);
  for (const auto& robot : spec.robots) {
    const auto csv = test_support::read_csv(out / (robot.id + ".csv"));
    double uncoupled = 0.0, coupled = 0.0;
    for (std::size_t k = 0; k < csv.at("t").size(); ++k) {
      uncoupled = std::max(uncoupled, std::abs(csv.at("qref2")[k] - csv.at("qdes2")[k]));
      coupled = std::max(coupled, std::abs(csv.at("qref1")[k] - csv.at("qdes1")[k]));
    }
    EXPECT_EQ(uncoupled, 0.0) << robot.id;
    EXPECT_GT(coupled, 0.1) << robot.id;  // 2 · (0.4 + 0.5) rad at the start
  }
  fs::remove_all(out);
}

// Two arms; b's clock runs 2 ms ahead and 100 ppm fast, a's is exact.
const std::string kClocks = R"(name: clocks
control_period: 0.001
duration: 1.0
defaults:
  plant: {type: planar, plane: vertical, links: [{length: 0.5, mass: 2.0}, {length: 0.4, mass: 1.5}]}
  controller: {type: pdplus, kp: 100, kd: 20}
robots:
  - {id: a, initial: {q: [0.1, -0.1]}}
  - {id: b, initial: {q: [-0.1, 0.1]}}
coupling: {topology: all-to-all, gain: 1.0}
trajectory: {type: sinusoid, amplitude: [0.5, 0.3], frequency: 0.25}
clocks: {b: {offset: 0.002, drift_ppm: 100}}
)";

TEST(SimClocks, AnOffsetAndADriftChangeSampleAgesExactlyAsConfigured) {
  // Arrange: an ideal network, so a sample sent at step k - 1 is used at step k.
  const SwarmSpec spec = load_swarm_text(kClocks, "clocks.yaml");
  ASSERT_EQ(spec.robots[1].clock.offset_s, 0.002);

  // Act
  const SimResult r = run_simulation(spec, {});

  // Assert, with P = 1 ms and steps k = 1 .. 1000:
  //   a ages b's samples by k P - ((k - 1) P + 2 ms + 1e-4 (k - 1) P) = P - 2 ms - 1e-4 (k - 1) P,
  //   b ages a's by k P + 2 ms + 1e-4 k P - (k - 1) P = P + 2 ms + 1e-4 k P.
  ASSERT_FALSE(r.diverged);
  const auto& a = r.robots[0];
  const auto& b = r.robots[1];
  EXPECT_EQ(a.peer_age_count, 1000u);
  EXPECT_NEAR(a.peer_age_max_s, 0.001 - 0.002, 1e-8);
  EXPECT_NEAR(a.peer_age_min_s, 0.001 - 0.002 - 1e-4 * 0.999, 1e-8);
  EXPECT_NEAR(b.peer_age_min_s, 0.001 + 0.002 + 1e-4 * 0.001, 1e-8);
  EXPECT_NEAR(b.peer_age_max_s, 0.001 + 0.002 + 1e-4 * 1.0, 1e-8);
  EXPECT_EQ(a.counters.dropped_future, 0u) << "1.1 ms ahead is inside agent.future_tolerance (5 ms)";

  // Without clocks: every age is the one period the network takes, on both robots.
  SwarmSpec exact = spec;
  for (auto& robot : exact.robots) robot.clock = {};
  const SimResult e = run_simulation(exact, {});
  for (const auto& robot : e.robots) {
    EXPECT_NEAR(robot.peer_age_min_s, 0.001, 1e-12) << robot.id;
    EXPECT_NEAR(robot.peer_age_max_s, 0.001, 1e-12) << robot.id;
  }
}

TEST(SimClocks, AClockOfAnUnknownRobotIsRefusedWithItsLine) {
  std::string text = kClocks;
  text.replace(text.find("clocks: {b:"), 11, "clocks: {c:");
  try {
    (void)load_swarm_text(text, "clocks.yaml");
    FAIL() << "accepted";
  } catch (const SwarmFileError& err) {
    EXPECT_EQ(err.line(), 12) << err.what();
    EXPECT_NE(std::string(err.what()).find("clocks"), std::string::npos) << err.what();
  }
}

}  // namespace
}  // namespace robosync::swarm
