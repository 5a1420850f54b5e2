// Delay-aware coupling (PeerPrediction::Kinematic): a peer sample of age Δ is carried to now
// along the peer's own q̇ and q̈ before it enters q_ri, so a peer moving at constant
// acceleration is coupled at where it is now, not where it was.

#include <gtest/gtest.h>

#include "robosync/agent/agent.hpp"
#include "robosync/control/pd_plus.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/transport/sim_transport.hpp"

namespace robosync::agent {
namespace {

constexpr TimeNs kMs = 1'000'000;

std::unique_ptr<control::JointController> pdplus() {
  auto arm = std::make_unique<plants::PlanarArm>(
      std::vector<plants::PlanarLink>{plants::PlanarLink::uniform_rod(0.5, 2.0), plants::PlanarLink::uniform_rod(0.4, 1.5)},
      plants::Plane::Vertical);
  return std::make_unique<control::PdPlusController>(std::move(arm), Vector::Constant(2, 100.0), Vector::Constant(2, 20.0));
}

/// The motion at constant acceleration every party follows: q(t) = q0 + v0 t + ½ a t².
struct ConstantAcceleration {
  Vector q0 = (Vector(2) << 0.1, -0.2).finished();
  Vector v0 = (Vector(2) << 0.8, -0.5).finished();
  Vector a = (Vector(2) << 2.0, 3.0).finished();
  [[nodiscard]] Vector q(double t) const { return q0 + v0 * t + 0.5 * a * t * t; }
  [[nodiscard]] Vector qd(double t) const { return v0 + a * t; }
};

struct Lag {
  double reference = 0.0;  ///< max |q_r − q_d| over the last half of the run
  double position = 0.0;   ///< max |q̂_b − q_b(now)|
  double velocity = 0.0;   ///< max |q̂̇_b − q̇_b(now)|
  TimeNs age = 0;          ///< the age of the peer sample in the last step
};

/// Agent "a" rides the motion exactly, as do q_d and peer "b", whose samples reach "a" 20 ms
/// after their stamp; returns how far a's view of b and its coupled reference lag.
Lag run(PeerPrediction prediction) {
  transport::SimNetwork net(1, 0.5);
  auto a_net = net.connect("a", {"b"});
  auto b_net = net.connect("b", {"a"});
  transport::ManualClock clock;
  AgentOptions opt;
  opt.rejoin_blend_s = 0.0;
  opt.peer_prediction = prediction;
  Agent sut(clock, *a_net, pdplus(), {Vector::Constant(2, 1.0)}, opt);
  const ConstantAcceleration m;
  const TimeNs delay = 20 * kMs;
  Vector q, qd, qdd = m.a, u = Vector::Zero(2);
  Lag lag;
  for (int k = 0; k <= 200; ++k) {
    const TimeNs now = k * kMs;
    const double t = transport::to_seconds(now);
    transport::DesiredMessage d;
    d.sequence = static_cast<std::uint64_t>(k + 1);
    d.source_time = now;
    d.q = m.q(t);
    d.qd = m.qd(t);
    d.qdd = m.a;
    net.coordinator().publish_desired(d);
    if (now >= delay) {
      const double ts = transport::to_seconds(now - delay);
      transport::StateMessage s;
      s.robot_id = "b";
      s.sequence = static_cast<std::uint64_t>(k);
      s.source_time = now - delay;
      s.q = m.q(ts);
      s.qd = m.qd(ts);
      s.qdd = m.a;
      b_net->publish_state(s);
    }
    clock.set(now);
    net.deliver_until(now);
    q = m.q(t);
    qd = m.qd(t);
    sut.step(Measurement{&q, &qd, &qdd}, u);
    if (k >= 100 && sut.peer_position(0) != nullptr) {
      lag.reference = std::max(lag.reference, (sut.last_step().reference_q - sut.last_step().desired_q).norm());
      lag.position = std::max(lag.position, (*sut.peer_position(0) - m.q(t)).norm());
      lag.velocity = std::max(lag.velocity, (*sut.peer_velocity(0) - m.qd(t)).norm());
      lag.age = sut.peer_age(0);
    }
  }
  return lag;
}

TEST(KinematicPrediction, RemovesTheSteadyLagOfAPeerAtConstantAcceleration) {
  const Lag none = run(PeerPrediction::None);
  const Lag kinematic = run(PeerPrediction::Kinematic);

  ASSERT_EQ(kinematic.age, 20 * kMs);
  // As received, b is where it was 20 ms ago: |q̇| Δ ≈ 1.6 rad/s · 0.02 s of lag, in q_r too (K = 1).
  EXPECT_GT(none.position, 0.015);
  EXPECT_GT(none.reference, 0.015);
  EXPECT_GT(none.velocity, 0.05);  // |q̈| Δ
  // Carried along its own q̇ and q̈ it is where it is now (Taylor is exact at constant q̈).
  EXPECT_LT(kinematic.position, 1e-12);
  EXPECT_LT(kinematic.velocity, 1e-12);
  EXPECT_LT(kinematic.reference, 1e-12);
}

TEST(KinematicPrediction, CarriesTheVelocityWhereTaylorDoesNot) {
  const Lag taylor = run(PeerPrediction::Taylor);
  const Lag kinematic = run(PeerPrediction::Kinematic);

  EXPECT_LT(taylor.position, 1e-12);
  EXPECT_NEAR(taylor.velocity, (ConstantAcceleration{}.a * 0.02).norm(), 1e-9);  // q̈ Δ behind
  EXPECT_LT(kinematic.velocity, 1e-12);
}

}  // namespace
}  // namespace robosync::agent
