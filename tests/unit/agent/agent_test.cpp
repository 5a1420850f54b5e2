#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "robosync/agent/agent.hpp"
#include "robosync/control/pd_plus.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/transport/sim_transport.hpp"

namespace robosync::agent {
namespace {

using transport::from_seconds;
constexpr TimeNs kMs = 1'000'000;

plants::PlanarArm arm() {
  return plants::PlanarArm({plants::PlanarLink::uniform_rod(0.5, 2.0), plants::PlanarLink::uniform_rod(0.4, 1.5)},
                           plants::Plane::Vertical);
}

std::unique_ptr<control::JointController> pdplus() {
  return std::make_unique<control::PdPlusController>(std::make_unique<plants::PlanarArm>(arm()), Vector::Constant(2, 100.0),
                                                     Vector::Constant(2, 20.0));
}

/// Agent "a" coupled to "b" on a real sim network; the test plays "b" and the coordinator.
class AgentTest : public ::testing::Test {
 protected:
  void make(AgentOptions options = {}, std::unique_ptr<control::Trajectory> local = nullptr) {
    net_ = std::make_unique<transport::SimNetwork>(1, 0.5);
    a_net_ = net_->connect("a", {"b"});
    b_net_ = net_->connect("b", {"a"});
    sut_ = std::make_unique<Agent>(clock_, *a_net_, pdplus(), std::vector<Vector>{Vector::Constant(2, 1.0)}, options,
                                   std::move(local), 0);
  }

  transport::StateMessage peer_sample(std::uint64_t seq, TimeNs stamp, const Vector& q) const {
    transport::StateMessage m;
    m.robot_id = "b";
    m.sequence = seq;
    m.source_time = stamp;
    m.q = q;
    m.qd = Vector::Zero(2);
    m.qdd = Vector::Zero(2);
    return m;
  }

  void publish_desired(TimeNs stamp, const Vector& q) {
    transport::DesiredMessage d;
    d.sequence = static_cast<std::uint64_t>(stamp / kMs + 1);
    d.source_time = stamp;
    d.q = q;
    d.qd = Vector::Zero(2);
    d.qdd = Vector::Zero(2);
    net_->coordinator().publish_desired(d);
  }

  /// One control instant at t: deliver, then step "a" at rest at q_a.
  StepStatus step_at(TimeNs t) {
    clock_.set(t);
    net_->deliver_until(t);
    const Measurement m{&q_a_, &zero_, &zero_};
    return sut_->step(m, u_);
  }

  transport::ManualClock clock_;
  std::unique_ptr<transport::SimNetwork> net_;
  std::unique_ptr<transport::Transport> a_net_, b_net_;
  std::unique_ptr<Agent> sut_;
  Vector q_a_ = Vector::Constant(2, 0.2);
  Vector zero_ = Vector::Zero(2);
  Vector u_ = Vector::Zero(2);
};

TEST_F(AgentTest, AValidPeerSampleEntersTheCoupledReference) {
  AgentOptions opt;
  opt.rejoin_blend_s = 0.0;
  opt.peer_prediction = PeerPrediction::None;
  make(opt);
  publish_desired(0, Vector::Zero(2));
  b_net_->publish_state(peer_sample(1, 0, Vector::Constant(2, -0.3)));

  step_at(kMs);

  EXPECT_EQ(sut_->counters().samples_accepted, 1U);
  EXPECT_EQ(sut_->last_step().peers_used, 1);
  EXPECT_DOUBLE_EQ(sut_->peer_weight(0), 1.0);
  // q_r = q_d − K (q_a − q_b) = 0 − (0.2 − (−0.3))
  EXPECT_NEAR(sut_->last_step().reference_q[0], -0.5, 1e-12);
  EXPECT_EQ(sut_->peer_age(0), kMs);
}

struct BadSample {
  std::string name;
  std::function<void(transport::StateMessage&)> spoil;
  std::uint64_t AgentCounters::*counter;
};

class AgentRefuses : public AgentTest, public ::testing::WithParamInterface<BadSample> {};

TEST_P(AgentRefuses, ABadPeerSampleIsDroppedCountedAndNeverUsed) {
  make();
  publish_desired(0, Vector::Zero(2));
  auto m = peer_sample(1, 0, Vector::Constant(2, -0.3));
  GetParam().spoil(m);
  b_net_->publish_state(m);

  step_at(kMs);
  step_at(2 * kMs);  // seeing the same bad sample again does not count it twice

  EXPECT_EQ(sut_->counters().*(GetParam().counter), 1U);
  EXPECT_EQ(sut_->counters().samples_accepted, 0U);
  EXPECT_EQ(sut_->last_step().peers_used, 0);
  EXPECT_EQ(sut_->last_step().reference_q, Vector::Zero(2));  // q_r = q_d: nothing of the peer
  EXPECT_TRUE(u_.allFinite());
}

INSTANTIATE_TEST_SUITE_P(
    Samples, AgentRefuses,
    ::testing::Values(
        BadSample{"NaN", [](transport::StateMessage& m) { m.q[1] = std::numeric_limits<double>::quiet_NaN(); },
                  &AgentCounters::dropped_nonfinite},
        BadSample{"Inf", [](transport::StateMessage& m) { m.qdd[0] = std::numeric_limits<double>::infinity(); },
                  &AgentCounters::dropped_nonfinite},
        BadSample{"WrongDimension", [](transport::StateMessage& m) { m.q = Vector::Zero(3); },
                  &AgentCounters::dropped_dimension},
        BadSample{"AnotherRobotsId", [](transport::StateMessage& m) { m.robot_id = "c"; },
                  &AgentCounters::dropped_wrong_id},
        BadSample{"StampedInTheFuture", [](transport::StateMessage& m) { m.source_time = 50 * kMs; },
                  &AgentCounters::dropped_future},
        BadSample{"StampedAtTheEndOfTime",
                  [](transport::StateMessage& m) { m.source_time = std::numeric_limits<TimeNs>::max(); },
                  &AgentCounters::dropped_future},
        BadSample{"AlreadyStaleOnArrival",
                  [](transport::StateMessage& m) { m.source_time = std::numeric_limits<TimeNs>::min(); },
                  &AgentCounters::dropped_stale},
        BadSample{"HugePosition", [](transport::StateMessage& m) { m.q[0] = 1e300; }, &AgentCounters::dropped_out_of_range},
        BadSample{"HugeAcceleration", [](transport::StateMessage& m) { m.qdd[1] = -1e9; },
                  &AgentCounters::dropped_out_of_range}),
    [](const auto& param_info) { return param_info.param.name; });

TEST_F(AgentTest, ASequenceNumberGoingBackwardsIsDroppedAndTheNewerSampleKept) {
  AgentOptions opt;
  opt.rejoin_blend_s = 0.0;
  opt.peer_prediction = PeerPrediction::None;
  make(opt);
  publish_desired(0, Vector::Zero(2));
  b_net_->publish_state(peer_sample(5, 0, Vector::Constant(2, -0.3)));
  step_at(kMs);

  b_net_->publish_state(peer_sample(3, kMs, Vector::Constant(2, 9.0)));
  step_at(2 * kMs);

  EXPECT_EQ(sut_->counters().dropped_backwards, 1U);
  EXPECT_EQ(sut_->last_step().peers_used, 1);
  EXPECT_NEAR(sut_->last_step().reference_q[0], -0.5, 1e-12);
}

TEST_F(AgentTest, AStalePeerLeavesTheCouplingAndFreezesNowhere) {
  AgentOptions opt;
  opt.peer_timeout_s = 0.010;
  make(opt);
  b_net_->publish_state(peer_sample(1, 0, Vector::Constant(2, -0.3)));
  for (int k = 1; k <= 10; ++k) step_at(k * kMs);
  ASSERT_EQ(sut_->last_step().peers_used, 1);

  step_at(11 * kMs);  // the only sample is now 11 ms old

  EXPECT_EQ(sut_->last_step().peers_used, 0);
  EXPECT_EQ(sut_->peer_weight(0), 0.0);
  EXPECT_EQ(sut_->counters().peers_lost, 1U);
  EXPECT_GE(sut_->counters().stale_peer_steps, 1U);
}

TEST_F(AgentTest, AReturningPeerIsBlendedInLinearly) {
  AgentOptions opt;
  opt.rejoin_blend_s = 0.010;
  make(opt);
  for (int k = 0; k <= 20; ++k) {
    b_net_->publish_state(peer_sample(static_cast<std::uint64_t>(k + 1), k * kMs, Vector::Constant(2, -0.3)));
    step_at((k + 1) * kMs);
    // joined at 1 ms: weight (t − 1 ms) / 10 ms, capped at 1
    EXPECT_NEAR(sut_->peer_weight(0), std::min(1.0, k / 10.0), 1e-12) << "k = " << k;
  }
  EXPECT_EQ(sut_->counters().peers_joined, 1U);
}

TEST_F(AgentTest, ATransportDownEventRemovesThePeerAtOnce) {
  AgentOptions opt;
  opt.peer_timeout_s = 10.0;  // the age check alone would keep it for 10 s
  make(opt);
  net_ = nullptr;  // replace the network by one with a short lease
  net_ = std::make_unique<transport::SimNetwork>(1, 0.005);
  a_net_ = net_->connect("a", {"b"});
  b_net_ = net_->connect("b", {"a"});
  sut_ = std::make_unique<Agent>(clock_, *a_net_, pdplus(), std::vector<Vector>{Vector::Constant(2, 1.0)}, opt);
  b_net_->publish_state(peer_sample(1, 0, Vector::Constant(2, -0.3)));
  step_at(kMs);
  ASSERT_EQ(sut_->last_step().peers_used, 1);

  for (int k = 2; k <= 6; ++k) step_at(k * kMs);

  EXPECT_EQ(sut_->last_step().peers_used, 0);
  EXPECT_EQ(sut_->counters().peers_lost, 1U);
}

TEST_F(AgentTest, AStaleDesiredStreamFallsBackToTheLocalTrajectory) {
  AgentOptions opt;
  opt.desired_timeout_s = 0.003;
  const Vector goal = Vector::Constant(2, 1.0);
  make(opt, std::make_unique<control::QuinticTrajectory>(Vector::Zero(2), goal, 1.0));
  publish_desired(0, Vector::Constant(2, 0.7));  // the stream's value differs from the trajectory
  step_at(0);
  ASSERT_NEAR(sut_->last_step().desired_q[0], 0.7, 1e-12);

  step_at(10 * kMs);  // the only streamed sample is 10 ms old

  control::QuinticTrajectory truth(Vector::Zero(2), goal, 1.0);
  auto s = truth.make_sample();
  truth.evaluate(0.010, s);
  EXPECT_NEAR(sut_->last_step().desired_q[0], s.pos[0], 1e-15);
  EXPECT_EQ(sut_->counters().desired_fallbacks, 1U);
}

TEST_F(AgentTest, ADesiredSampleStampedAtTheEdgeOfTimeIsTooOldNotAnOverflow) {
  make();
  transport::DesiredMessage d;
  d.sequence = 1;
  d.source_time = std::numeric_limits<TimeNs>::min();  // now − stamp would overflow int64 (UBSan)
  d.q = d.qd = d.qdd = Vector::Constant(2, 0.5);
  net_->coordinator().publish_desired(d);

  step_at(kMs);

  EXPECT_EQ(sut_->counters().desired_missing, 1U);  // too old to carry to now: held at rest
  EXPECT_EQ(sut_->last_step().desired_qd, Vector::Zero(2));
  EXPECT_TRUE(u_.allFinite());
}

TEST_F(AgentTest, WithoutAnyDesiredSampleOrTrajectoryTheArmHoldsWhereItIs) {
  make();

  step_at(0);
  step_at(kMs);

  EXPECT_EQ(sut_->last_step().desired_q, q_a_);
  EXPECT_EQ(sut_->last_step().desired_qd, Vector::Zero(2));
  EXPECT_EQ(sut_->counters().desired_missing, 2U);
}

TEST_F(AgentTest, ReferencePredictionCarriesAPeerOnQdExactlyToNow) {
  AgentOptions opt;
  opt.rejoin_blend_s = 0.0;
  opt.peer_prediction = PeerPrediction::Reference;
  const Vector start = Vector::Zero(2);
  const Vector goal = Vector::Constant(2, 1.0);
  make(opt);
  control::QuinticTrajectory traj(start, goal, 0.5);
  auto s = traj.make_sample();
  // The peer sits exactly on q_d; its samples arrive 5 ms late (we stamp them 5 ms back).
  for (int k = 0; k <= 100; ++k) {
    const TimeNs t = k * kMs;
    traj.evaluate(transport::to_seconds(t), s);
    transport::DesiredMessage d;
    d.sequence = static_cast<std::uint64_t>(k + 1);
    d.source_time = t;
    d.q = s.pos;
    d.qd = s.vel;
    d.qdd = s.acc;
    net_->coordinator().publish_desired(d);
    if (k >= 5) {
      traj.evaluate(transport::to_seconds(t - 5 * kMs), s);
      transport::StateMessage m = peer_sample(static_cast<std::uint64_t>(k), t - 5 * kMs, s.pos);
      m.qd = s.vel;
      m.qdd = s.acc;
      b_net_->publish_state(m);
    }
    clock_.set(t);
    net_->deliver_until(t);
    traj.evaluate(transport::to_seconds(t), s);
    q_a_ = s.pos;  // "a" is on q_d too
    const Measurement meas{&s.pos, &s.vel, &s.acc};
    sut_->step(meas, u_);
  }
  ASSERT_EQ(sut_->last_step().peers_used, 1);
  // Both on q_d: the prediction makes q_a − q̂_b vanish, so q_r is q_d (6 ms of age removed).
  EXPECT_LT((sut_->last_step().reference_q - sut_->last_step().desired_q).norm(), 1e-9);
}

TEST_F(AgentTest, BadOptionsAreRefusedWithTheirName) {
  net_ = std::make_unique<transport::SimNetwork>(1, 0.5);
  a_net_ = net_->connect("a", {"b"});
  AgentOptions opt;
  opt.peer_timeout_s = -1.0;
  try {
    Agent agent(clock_, *a_net_, pdplus(), {Vector::Ones(2)}, opt);
    FAIL() << "negative peer_timeout accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("peer_timeout"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Agent(clock_, *a_net_, pdplus(), {}, AgentOptions{}), std::invalid_argument);
}


/// PD+ whose output turns NaN while `*poisoned` (a controller bug, a singular model).
class PoisonableController final : public control::JointController {
 public:
  explicit PoisonableController(const bool* poisoned) : inner_(pdplus()), poisoned_(poisoned) {}
  [[nodiscard]] int dof() const noexcept override { return 2; }
  [[nodiscard]] std::string describe() const override { return "poisonable PD+"; }
  control::ControlStatus update(const control::ControlInput& in, Vector& u, Vector& qdd_expected) noexcept override {
    const auto st = inner_->update(in, u, qdd_expected);
    if (*poisoned_) u[0] = std::numeric_limits<double>::quiet_NaN();  // reported Ok: the agent must look itself
    return st;
  }

 private:
  std::unique_ptr<control::JointController> inner_;
  const bool* poisoned_;
};

class SafeStopTest : public AgentTest {
 protected:
  void make_with(AgentOptions options) {
    net_ = std::make_unique<transport::SimNetwork>(1, 0.5);
    a_net_ = net_->connect("a", {"b"});
    b_net_ = net_->connect("b", {"a"});
    sut_ = std::make_unique<Agent>(clock_, *a_net_, std::make_unique<PoisonableController>(&poisoned_),
                                   std::vector<Vector>{Vector::Constant(2, 1.0)}, options);
  }
  bool poisoned_ = false;
};

TEST_F(SafeStopTest, ANonFiniteControllerOutputTripsALatchedHoldAtRest) {
  make_with({});
  publish_desired(0, Vector::Constant(2, 1.0));  // far from q_a: PD+ pushes hard
  step_at(kMs);
  ASSERT_FALSE(sut_->safe_stop().tripped());

  poisoned_ = true;
  EXPECT_EQ(step_at(2 * kMs), StepStatus::ControllerFault);
  EXPECT_EQ(u_, Vector::Zero(2)) << "even the hold is NaN: nothing is commanded";
  poisoned_ = false;
  for (int k = 3; k <= 10; ++k) EXPECT_EQ(step_at(k * kMs), StepStatus::SafeStop) << k;

  EXPECT_EQ(sut_->safe_stop().reason, SafeStopReason::ControllerOutput);
  EXPECT_EQ(sut_->safe_stop().time, 2 * kMs);
  EXPECT_EQ(sut_->counters().controller_faults, 1U);
  EXPECT_EQ(sut_->counters().hold_faults, 1U);
  // The hold tracks rest where it stopped (q_a), not the desired 1.0: at rest there, PD+
  // commands gravity compensation only, the same as tracking q_r = q_a with zero velocity.
  EXPECT_EQ(sut_->last_step().reference_q, q_a_);
  ASSERT_TRUE(u_.allFinite());
  const Vector u_hold = u_;
  make();  // a healthy agent asked to rest at q_a
  publish_desired(0, q_a_);
  step_at(kMs);
  EXPECT_NEAR((u_hold - u_).norm(), 0.0, 1e-9);
}

TEST_F(SafeStopTest, LeavingTheJointLimitsTripsAStopNamingTheJoint) {
  AgentOptions opt;
  opt.limits.q_min = Vector::Constant(2, -1.0);
  opt.limits.q_max = Vector::Constant(2, 1.0);
  opt.limits.qd_max = Vector::Constant(2, 2.0);
  make_with(opt);
  publish_desired(0, Vector::Zero(2));
  q_a_ << 0.2, 1.25;

  EXPECT_EQ(step_at(kMs), StepStatus::SafeStop);

  const auto& stop = sut_->safe_stop();
  EXPECT_EQ(stop.reason, SafeStopReason::JointLimit);
  EXPECT_EQ(stop.joint, 1);
  EXPECT_DOUBLE_EQ(stop.value, 1.25);
  EXPECT_DOUBLE_EQ(stop.limit, 1.0);
  EXPECT_TRUE(u_.allFinite());
  q_a_ << 0.2, 0.5;  // back inside: still stopped (latched)
  EXPECT_EQ(step_at(2 * kMs), StepStatus::SafeStop);
}

TEST_F(SafeStopTest, TooFastAJointTripsAVelocityStop) {
  AgentOptions opt;
  opt.limits.qd_max = Vector::Constant(2, 2.0);
  make_with(opt);
  publish_desired(0, Vector::Zero(2));
  step_at(kMs);
  Vector fast(2);
  fast << -2.5, 0.0;
  clock_.set(2 * kMs);
  net_->deliver_until(2 * kMs);
  const Measurement m{&q_a_, &fast, &zero_};

  EXPECT_EQ(sut_->step(m, u_), StepStatus::SafeStop);

  EXPECT_EQ(sut_->safe_stop().reason, SafeStopReason::VelocityLimit);
  EXPECT_EQ(sut_->safe_stop().joint, 0);
  EXPECT_DOUBLE_EQ(sut_->safe_stop().value, -2.5);
}

TEST_F(SafeStopTest, ANonFiniteMeasuredStateStopsWithNoCommandAtAll) {
  make_with({});
  publish_desired(0, Vector::Zero(2));
  q_a_[0] = std::numeric_limits<double>::quiet_NaN();

  EXPECT_EQ(step_at(kMs), StepStatus::SafeStop);

  EXPECT_EQ(sut_->safe_stop().reason, SafeStopReason::StateNotFinite);
  EXPECT_EQ(u_, Vector::Zero(2));
}

TEST(AgentOptions, LimitsOfTheWrongSizeOrOrderAreRefusedAtConstruction) {
  transport::ManualClock clock;
  transport::SimNetwork net(1, 0.5);
  auto ep = net.connect("a", {});
  AgentOptions opt;
  opt.limits.q_max = Vector::Constant(3, 1.0);
  EXPECT_THROW(Agent(clock, *ep, pdplus(), {}, opt), std::invalid_argument);
  opt.limits.q_max = Vector::Constant(2, 1.0);
  opt.limits.q_min = Vector::Constant(2, 1.0);
  EXPECT_THROW(Agent(clock, *ep, pdplus(), {}, opt), std::invalid_argument);
  opt.limits = {};
  opt.sample_bounds.velocity = 0.0;
  EXPECT_THROW(Agent(clock, *ep, pdplus(), {}, opt), std::invalid_argument);
}

TEST(SampleCheck, EveryVerdictHasAName) {
  for (const auto v : {SampleVerdict::Ok, SampleVerdict::WrongId, SampleVerdict::Dimension, SampleVerdict::NonFinite,
                       SampleVerdict::OutOfRange, SampleVerdict::Future, SampleVerdict::Stale}) {
    EXPECT_STRNE(to_string(v), "?");
  }
}

}  // namespace
}  // namespace robosync::agent
