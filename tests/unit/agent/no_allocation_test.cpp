// A whole control period of a swarm allocates nothing once warmed up: network delivery, every
// agent's step (validation, prediction, coupled reference, PD+, publishing) and the plants.

#include <gtest/gtest.h>

#include "robosync/agent/agent.hpp"
#include "robosync/agent/hardware.hpp"
#include "robosync/control/optimal_torque.hpp"
#include "robosync/control/pd_plus.hpp"
#include "robosync/control/tracker.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/plants/simulator.hpp"
#include "robosync/transport/sim_transport.hpp"
#include "support/allocation_counter.hpp"

namespace robosync::agent {
namespace {

using Vector = Eigen::VectorXd;

plants::PlanarArm arm() {
  return plants::PlanarArm({plants::PlanarLink::uniform_rod(0.5, 2.0), plants::PlanarLink::uniform_rod(0.4, 1.5)},
                           plants::Plane::Vertical);
}

/// Warms a swarm up for 500 control periods (in-flight pools reach their steady size), then
/// counts the allocations of 2500 more: stream the desired sample, deliver, step every agent,
/// advance every plant.
long allocations_after_warm_up(transport::SimNetwork& net, transport::ManualClock& clock, const control::Trajectory& traj,
                               std::vector<std::unique_ptr<Agent>>& agents,
                               std::vector<std::unique_ptr<plants::PlantSimulator>>& plants_, std::vector<Vector>& u) {
  auto sample = traj.make_sample();
  transport::DesiredMessage d;
  d.q = d.qd = d.qdd = Vector::Zero(traj.dim());
  auto period = [&](long k) {
    const transport::TimeNs now = k * 1'000'000;
    clock.set(now);
    traj.evaluate(transport::to_seconds(now), sample);
    d.sequence = static_cast<std::uint64_t>(k + 1);
    d.source_time = now;
    d.q = sample.pos;
    d.qd = sample.vel;
    d.qdd = sample.acc;
    net.coordinator().publish_desired(d);
    net.deliver_until(now);
    for (std::size_t i = 0; i < agents.size(); ++i) {
      const auto& s = plants_[i]->state();
      agents[i]->step(Measurement{&s.q, &s.qd, &plants_[i]->acceleration()}, u[i]);
      plants_[i]->advance(u[i], 0.001);
    }
  };
  for (long k = 0; k < 500; ++k) period(k);
  const long before = robosync::testing::allocation_count();
  for (long k = 500; k < 3000; ++k) period(k);
  return robosync::testing::allocation_count() - before;
}

TEST(AgentStep, AllocatesNothingOnceWarmedUp) {
  transport::SimNetwork net(1, 0.1, transport::LinkImpairment{0.002, 0.001, 0.05, true});
  transport::ManualClock clock;
  const std::vector<std::string> ids{"a", "b", "c"};
  std::vector<std::unique_ptr<transport::Transport>> eps;
  std::vector<std::unique_ptr<Agent>> agents;
  std::vector<std::unique_ptr<plants::PlantSimulator>> plants_;
  control::SinusoidTrajectory traj(Vector::Zero(2), Vector::Constant(2, 0.3), Vector::Constant(2, 0.5), Vector::Zero(2));
  for (std::size_t i = 0; i < ids.size(); ++i) {
    std::vector<std::string> peers;
    for (const auto& id : ids) {
      if (id != ids[i]) peers.push_back(id);
    }
    eps.push_back(net.connect(ids[i], peers));
    auto ctl = std::make_unique<control::PdPlusController>(std::make_unique<plants::PlanarArm>(arm()),
                                                           Vector::Constant(2, 100.0), Vector::Constant(2, 20.0));
    agents.push_back(std::make_unique<Agent>(clock, *eps.back(), std::move(ctl), std::vector<Vector>(2, Vector::Ones(2)),
                                             AgentOptions{}, traj.clone(), 0));
    plants_.push_back(std::make_unique<plants::PlantSimulator>(
        std::make_unique<plants::PlanarArm>(arm()), plants::JointState{Vector::Constant(2, 0.1 * static_cast<double>(i)), Vector::Zero(2)}, 2));
  }
  std::vector<Vector> u(agents.size(), Vector::Zero(2));
  EXPECT_EQ(allocations_after_warm_up(net, clock, traj, agents, plants_, u), 0)
      << "allocations in 2500 control periods of 3 agents";
  EXPECT_GT(agents[0]->counters().samples_accepted, 2000U);  // the loop really exchanged samples
}

TEST(AgentStep, TrippingTheSafeStopAndHoldingAllocatesNothing) {
  transport::SimNetwork net(1, 0.1);
  transport::ManualClock clock;
  const std::vector<std::string> ids{"a", "b"};
  std::vector<std::unique_ptr<transport::Transport>> eps;
  std::vector<std::unique_ptr<Agent>> agents;
  std::vector<std::unique_ptr<plants::PlantSimulator>> plants_;
  // q_d = 0.3 sin(π t) passes −0.2 at t ≈ 1.23 s: inside the counted periods (0.5 to 3 s).
  control::SinusoidTrajectory traj(Vector::Zero(2), Vector::Constant(2, 0.3), Vector::Constant(2, 0.5), Vector::Zero(2));
  for (std::size_t i = 0; i < ids.size(); ++i) {
    eps.push_back(net.connect(ids[i], {ids[1 - i]}));
    AgentOptions opt;
    if (i == 0) opt.limits.q_min = Vector::Constant(2, -0.2);
    auto ctl = std::make_unique<control::PdPlusController>(std::make_unique<plants::PlanarArm>(arm()),
                                                           Vector::Constant(2, 100.0), Vector::Constant(2, 20.0));
    agents.push_back(std::make_unique<Agent>(clock, *eps.back(), std::move(ctl), std::vector<Vector>(1, Vector::Ones(2)),
                                             opt, traj.clone(), 0));
    plants_.push_back(std::make_unique<plants::PlantSimulator>(std::make_unique<plants::PlanarArm>(arm()),
                                                               plants::JointState{Vector::Zero(2), Vector::Zero(2)}, 2));
  }
  std::vector<Vector> u(agents.size(), Vector::Zero(2));
  EXPECT_EQ(allocations_after_warm_up(net, clock, traj, agents, plants_, u), 0);
  ASSERT_TRUE(agents[0]->safe_stop().tripped());
  EXPECT_GT(agents[0]->safe_stop().time, 500'000'000);  // within the counted periods
  EXPECT_EQ(agents[0]->safe_stop().reason, SafeStopReason::JointLimit);
}

TEST(Hardware, TheSimulatedArmTheDelayModelAndALostMeasurementAllocateNothing) {
  SimulatedHardware hw(std::make_unique<plants::PlanarArm>(arm()), {Vector::Constant(2, 0.2), Vector::Zero(2)}, 2, 0.001);
  MeasurementDelay delay(2, 0.0025, 0.001);
  transport::SimNetwork net(1, 0.1);
  transport::ManualClock clock;
  auto a = net.connect("a", {"b"});
  auto b = net.connect("b", {"a"});
  Agent agent(clock, *a,
              std::make_unique<control::PdPlusController>(std::make_unique<plants::PlanarArm>(arm()), Vector::Constant(2, 100.0),
                                                          Vector::Constant(2, 20.0)),
              std::vector<Vector>(1, Vector::Ones(2)), AgentOptions{});
  Vector u = Vector::Zero(2);
  Measurement m;
  transport::StateMessage got;  // b's inbox, kept
  hw.activate(0);
  auto period = [&](long k) {
    clock.set(k * 1'000'000);
    net.deliver_until(k * 1'000'000);
    (void)b->latest_peer_state(0, got);
    hw.read(k * 1'000'000 + (k % 3) * 200'000, m);  // late wake-ups: more than one RK4 piece
    delay.push(*m.q, *m.qd, *m.qdd);
    Measurement seen = delay.measurement();
    if (k >= 2000) seen.status = MeasurementStatus::Stale;  // the driver gone: the lost-measurement path
    agent.step(seen, u);
    hw.write(k * 1'000'000, u);
  };
  for (long k = 0; k < 500; ++k) period(k);
  const long before = robosync::testing::allocation_count();
  for (long k = 500; k < 3000; ++k) period(k);
  EXPECT_EQ(robosync::testing::allocation_count() - before, 0);
  EXPECT_EQ(agent.safe_stop().reason, SafeStopReason::MeasurementStale);
}

TEST(AgentStep, ATaskSpaceMixedSwarmAllocatesNothingOnceWarmedUp) {
  // Two SCARA arms and a redundant arm coupled on their end-effectors: peers' q of another size,
  // x validation, the task-space reference and the optimal torque controller.
  transport::SimNetwork net(1, 0.1, transport::LinkImpairment{0.002, 0.001, 0.05, true});
  transport::ManualClock clock;
  const std::vector<std::string> ids{"s1", "s2", "r1"};
  const std::vector<Vector> q0{Eigen::Vector2d(0.0, 1.6), Eigen::Vector2d(-0.3, 1.9), Eigen::Vector3d(-1.19, 2.045, 0.345)};
  std::vector<std::unique_ptr<transport::Transport>> eps;
  std::vector<std::unique_ptr<Agent>> agents;
  std::vector<std::unique_ptr<plants::PlantSimulator>> plants_;
  std::vector<Vector> u;
  control::TrapezoidalLineTrajectory traj(control::Vector2(0.30, 0.10), control::Vector2(0.20, -0.20), 0.2, 0.3);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    std::vector<std::string> peers;
    for (const auto& id : ids) {
      if (id != ids[i]) peers.push_back(id);
    }
    eps.push_back(net.connect(ids[i], peers));
    const plants::PlanarArm model = q0[i].size() == 2 ? plants::make_seed_b_scara() : plants::make_seed_c_redundant_arm();
    control::OptimalTorqueParams p;
    p.kp = control::Vector2(900, 900);
    p.kv = control::Vector2(60, 60);
    p.tau_max = Vector::Constant(q0[i].size(), 100.0);
    p.null_space = control::NullSpaceSchedule{0.0, 1e-4, 20.0};
    auto tracker = std::make_unique<control::TaskSpaceTracker>(
        std::make_unique<control::OptimalTorqueController>(std::make_unique<plants::PlanarArm>(model), p));
    agents.push_back(std::make_unique<Agent>(clock, *eps.back(), std::move(tracker),
                                             std::vector<Vector>(2, Vector::Constant(2, 0.5)), AgentOptions{},
                                             traj.clone(), 0));
    plants_.push_back(std::make_unique<plants::PlantSimulator>(
        std::make_unique<plants::PlanarArm>(model), plants::JointState{q0[i], Vector::Zero(q0[i].size())}, 2));
    u.push_back(Vector::Zero(q0[i].size()));
  }
  EXPECT_EQ(allocations_after_warm_up(net, clock, traj, agents, plants_, u), 0)
      << "allocations in 2500 control periods of 3 task-space agents";
  for (const auto& a : agents) {
    EXPECT_GT(a->counters().samples_accepted, 2000U);
    EXPECT_EQ(a->counters().dropped_dimension, 0U);
    EXPECT_EQ(a->counters().controller_faults, 0U);
  }
}

TEST(AllocationCounter, SeesAnAllocation) {
  const long before = robosync::testing::allocation_count();
  auto v = std::make_unique<Vector>(Vector::Zero(100));
  EXPECT_GT(robosync::testing::allocation_count(), before);
}

}  // namespace
}  // namespace robosync::agent
