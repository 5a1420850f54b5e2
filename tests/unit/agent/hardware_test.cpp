// The hardware seam (agent/hardware.hpp): the simulated arm moves as robosync-agent moved it
// before the seam, the modeled measurement delay, and what a step does with a measurement that
// is held, stale or faulted.
#include <gtest/gtest.h>

#include <cmath>

#include "robosync/agent/hardware.hpp"
#include "robosync/control/pd_plus.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/transport/sim_transport.hpp"

namespace robosync::agent {
namespace {

constexpr TimeNs kMs = 1'000'000;

plants::PlanarArm arm() {
  return plants::PlanarArm({plants::PlanarLink::uniform_rod(0.5, 2.0), plants::PlanarLink::uniform_rod(0.4, 1.5)},
                           plants::Plane::Vertical);
}

plants::JointState start() { return {Vector::Constant(2, 0.3), Vector::Constant(2, -0.1)}; }

TEST(SimulatedHardware, MovesTheArmUnderTheHeldCommandForTheTimeThatPassedInPiecesOfAPeriod) {
  SimulatedHardware hw(std::make_unique<plants::PlanarArm>(arm()), start(), 2, 0.001);
  plants::PlantSimulator by_hand(std::make_unique<plants::PlanarArm>(arm()), start(), 2);
  Measurement m;
  hw.activate(100 * kMs);
  hw.read(100 * kMs, m);  // the first step measures the arm where it waited
  EXPECT_EQ(*m.q, start().q);
  EXPECT_EQ(m.status, MeasurementStatus::Fresh);
  const Vector u = Vector::Constant(2, 1.5);
  hw.write(100 * kMs, u);
  hw.read(100 * kMs + 2'500'000, m);  // a late step: 2.5 ms, three pieces
  for (int i = 0; i < 3; ++i) by_hand.advance(u, 0.0025 / 3);
  EXPECT_EQ(*m.q, by_hand.state().q);  // bit for bit: the arithmetic robosync-agent had inline
  EXPECT_EQ(*m.qd, by_hand.state().qd);
  EXPECT_EQ(*m.qdd, by_hand.acceleration());
}

TEST(SimulatedHardware, NeitherMovesNorTakesCommandsWhileInactive) {
  SimulatedHardware hw(std::make_unique<plants::PlanarArm>(arm()), start(), 1, 0.001);
  Measurement m;
  hw.write(0, Vector::Constant(2, 50.0));
  hw.read(5 * kMs, m);
  hw.read(10 * kMs, m);
  EXPECT_EQ(*m.q, start().q);
  hw.activate(10 * kMs);
  hw.read(10 * kMs, m);
  hw.read(11 * kMs, m);  // the command given while inactive was not kept: the arm moved under gravity alone
  plants::PlantSimulator by_hand(std::make_unique<plants::PlanarArm>(arm()), start(), 1);
  by_hand.advance(Vector::Zero(2), 0.001);
  EXPECT_EQ(*m.q, by_hand.state().q);
}

TEST(MeasurementDelay, HandsTheStateOfTheDelayEarlierInterpolatedBetweenPeriods) {
  MeasurementDelay none(1, 0.0, 0.001);
  MeasurementDelay d(1, 0.0015, 0.001);  // one and a half periods
  for (int k = 0; k < 6; ++k) {
    const Vector q = Vector::Constant(1, 10.0 * k), qd = Vector::Constant(1, k), qdd = Vector::Constant(1, -k);
    none.push(q, qd, qdd);
    d.push(q, qd, qdd);
    EXPECT_EQ((*none.measurement().q)[0], 10.0 * k);
    // Before there is history enough, the oldest state stands in (the initial one).
    const double back = k >= 2 ? k - 1.5 : 0.0;
    EXPECT_NEAR((*d.measurement().q)[0], 10.0 * back, 1e-12) << k;
    EXPECT_NEAR((*d.measurement().qd)[0], back, 1e-12) << k;
    EXPECT_NEAR((*d.measurement().qdd)[0], -back, 1e-12) << k;
  }
  EXPECT_DOUBLE_EQ(d.delay_s(), 0.0015);
  EXPECT_THROW(MeasurementDelay(1, -0.001, 0.001), std::invalid_argument);
}

/// Agent "a" coupled to "b" on a sim network; the test plays "b" and looks at what "a" sends.
class HardwareStatusTest : public ::testing::Test {
 protected:
  HardwareStatusTest() {
    a_net_ = net_.connect("a", {"b"});
    b_net_ = net_.connect("b", {"a"});
    AgentOptions o;
    o.limits.q_max = Vector::Constant(2, 1.0);
    sut_ = std::make_unique<Agent>(clock_, *a_net_,
                                   std::make_unique<control::PdPlusController>(std::make_unique<plants::PlanarArm>(arm()),
                                                                               Vector::Constant(2, 100.0), Vector::Constant(2, 20.0)),
                                   std::vector<Vector>{Vector::Constant(2, 1.0)}, o);
  }
  StepStatus step(TimeNs t, MeasurementStatus st, const Vector& q) {
    clock_.set(t);
    net_.deliver_until(t);
    const Measurement m{&q, &zero_, &zero_, st};
    const StepStatus r = sut_->step(m, u_);
    net_.deliver_until(t);
    return r;
  }
  /// Whether "b" got a new sample of "a" since the last call.
  bool b_heard_a() {
    transport::StateMessage m;
    const bool got = b_net_->latest_peer_state(0, m) && m.sequence != last_seq_;
    last_seq_ = m.sequence;
    return got;
  }
  transport::ManualClock clock_;
  transport::SimNetwork net_{1, 0.5};
  std::unique_ptr<transport::Transport> a_net_, b_net_;
  std::unique_ptr<Agent> sut_;
  Vector q_ = Vector::Constant(2, 0.2), zero_ = Vector::Zero(2), u_ = Vector::Zero(2);
  std::uint64_t last_seq_ = 0;
};

TEST_F(HardwareStatusTest, AHeldMeasurementIsUsedAsAFreshOne) {
  EXPECT_EQ(step(kMs, MeasurementStatus::Fresh, q_), StepStatus::Ok);
  EXPECT_TRUE(b_heard_a());
  EXPECT_EQ(step(2 * kMs, MeasurementStatus::Held, q_), StepStatus::Ok);
  EXPECT_TRUE(b_heard_a());
  EXPECT_FALSE(sut_->safe_stop().tripped());
  EXPECT_TRUE(u_.allFinite());
  EXPECT_GT(u_.norm(), 0.0);  // gravity is compensated
}

TEST_F(HardwareStatusTest, AStaleMeasurementTripsTheSafeStopCommandsNothingAndSilencesTheAgent) {
  ASSERT_EQ(step(kMs, MeasurementStatus::Fresh, q_), StepStatus::Ok);
  ASSERT_TRUE(b_heard_a());
  EXPECT_EQ(step(2 * kMs, MeasurementStatus::Stale, q_), StepStatus::SafeStop);
  EXPECT_EQ(sut_->safe_stop().reason, SafeStopReason::MeasurementStale);
  EXPECT_EQ(sut_->safe_stop().time, 2 * kMs);
  EXPECT_TRUE(sut_->safe_stop().measurement_lost());
  EXPECT_EQ(u_, Vector::Zero(2));
  EXPECT_FALSE(b_heard_a()) << "its peers must drop it: it says nothing about an arm it cannot measure";
  // Latched: a measurement that comes back does not restart it.
  EXPECT_EQ(step(3 * kMs, MeasurementStatus::Fresh, q_), StepStatus::SafeStop);
  EXPECT_EQ(u_, Vector::Zero(2));
  EXPECT_FALSE(b_heard_a());
  EXPECT_STREQ(to_string(SafeStopReason::MeasurementStale), "measurement_stale");
}

TEST_F(HardwareStatusTest, AFaultTripsAsHardwareFault) {
  EXPECT_EQ(step(kMs, MeasurementStatus::Fault, q_), StepStatus::SafeStop);
  EXPECT_EQ(sut_->safe_stop().reason, SafeStopReason::HardwareFault);
  EXPECT_EQ(u_, Vector::Zero(2));
  EXPECT_STREQ(to_string(SafeStopReason::HardwareFault), "hardware_fault");
}

TEST_F(HardwareStatusTest, AMeasurementLostAfterAnotherTripStopsTheHoldToo) {
  const Vector beyond = Vector::Constant(2, 1.2);  // past q_max
  EXPECT_EQ(step(kMs, MeasurementStatus::Fresh, beyond), StepStatus::SafeStop);
  EXPECT_EQ(sut_->safe_stop().reason, SafeStopReason::JointLimit);
  EXPECT_GT(u_.norm(), 0.0);  // the hold, computed from a good measurement
  EXPECT_TRUE(b_heard_a());
  EXPECT_EQ(step(2 * kMs, MeasurementStatus::Stale, beyond), StepStatus::SafeStop);
  EXPECT_EQ(sut_->safe_stop().reason, SafeStopReason::JointLimit);  // the first reason stays
  EXPECT_EQ(u_, Vector::Zero(2));  // but nothing is computed from a stale state
  EXPECT_FALSE(b_heard_a());
}

}  // namespace
}  // namespace robosync::agent
