// The agent in a task-space swarm: x_ri from peers' x, validation of x, and what it publishes.

#include <gtest/gtest.h>

#include <limits>

#include "robosync/agent/agent.hpp"
#include "robosync/control/optimal_torque.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/transport/sim_transport.hpp"

namespace robosync::agent {
namespace {

constexpr TimeNs kMs = 1'000'000;
using control::Vector2;

std::unique_ptr<control::TaskSpaceTracker> redundant_tracker() {
  control::OptimalTorqueParams p;
  p.kp = Vector2(900, 900);
  p.kv = Vector2(60, 60);
  return std::make_unique<control::TaskSpaceTracker>(std::make_unique<control::OptimalTorqueController>(
      std::make_unique<plants::PlanarArm>(plants::make_seed_c_redundant_arm()), p));
}

/// Agent "a" (a 3-DOF redundant arm) coupled in task space to "b" and "c"; the test plays the
/// peers (a 2-DOF SCARA and another 3-DOF arm: joint counts differ) and the coordinator.
class TaskSpaceAgent : public ::testing::Test {
 protected:
  void make(AgentOptions options = {}) {
    net_ = std::make_unique<transport::SimNetwork>(1, 0.5);
    a_net_ = net_->connect("a", {"b", "c"});
    b_net_ = net_->connect("b", {"a"});
    c_net_ = net_->connect("c", {"a"});
    sut_ = std::make_unique<Agent>(clock_, *a_net_, redundant_tracker(), std::vector<Vector>{K_ab_, K_ac_}, options);
  }

  static transport::StateMessage peer(const std::string& id, int joints, const Vector2& x, const Vector2& xd,
                                      const Vector2& xdd) {
    transport::StateMessage m;
    m.robot_id = id;
    m.sequence = 1;
    m.source_time = 0;
    m.q = m.qd = m.qdd = Vector::Zero(joints);
    m.x = x;
    m.xd = xd;
    m.xdd = xdd;
    return m;
  }

  void publish_desired(const Vector2& x, const Vector2& xd, const Vector2& xdd) {
    transport::DesiredMessage d;
    d.sequence = 1;
    d.source_time = kMs;
    d.q = x;
    d.qd = xd;
    d.qdd = xdd;
    net_->coordinator().publish_desired(d);
  }

  StepStatus step_at(TimeNs t) {
    clock_.set(t);
    net_->deliver_until(t);
    return sut_->step(Measurement{&q_a_, &qd_a_, &qdd_a_}, u_);
  }

  [[nodiscard]] const control::OptimalTorqueDiagnostics& diag() const {
    return dynamic_cast<const control::TaskSpaceTracker&>(sut_->tracker()).diagnostics();
  }

  transport::ManualClock clock_;
  std::unique_ptr<transport::SimNetwork> net_;
  std::unique_ptr<transport::Transport> a_net_, b_net_, c_net_;
  std::unique_ptr<Agent> sut_;
  Vector K_ab_ = Vector2(0.5, 0.8);
  Vector K_ac_ = Vector2(0.3, 0.2);
  Vector q_a_ = Eigen::Vector3d(-1.19, 2.045, 0.345);
  Vector qd_a_ = Eigen::Vector3d(0.1, -0.2, 0.3);
  Vector qdd_a_ = Vector::Zero(3);
  Vector u_ = Vector::Zero(3);
};

TEST_F(TaskSpaceAgent, TheCoupledReferenceIsTheFormulaOnTheEndEffectors) {
  AgentOptions opt;
  opt.rejoin_blend_s = 0.0;
  opt.peer_prediction = PeerPrediction::None;
  make(opt);
  const Vector2 xd_pos(0.30, 0.10), xd_vel(0.05, -0.1), xd_acc(0.2, 0.4);
  const Vector2 xb(0.25, 0.15), xbd(0.01, 0.02), xbdd(0.3, -0.1);
  const Vector2 xc(0.32, 0.02), xcd(-0.02, 0.0), xcdd(-0.2, 0.5);
  publish_desired(xd_pos, xd_vel, xd_acc);
  b_net_->publish_state(peer("b", 2, xb, xbd, xbdd));  // a SCARA: two joints
  c_net_->publish_state(peer("c", 3, xc, xcd, xcdd));

  ASSERT_EQ(step_at(kMs), StepStatus::Ok);
  ASSERT_EQ(sut_->last_step().peers_used, 2);

  const plants::PlanarArm arm = plants::make_seed_c_redundant_arm();
  plants::TaskJacobian J(2, 3);
  arm.jacobian(q_a_, J);
  const Vector2 xa = arm.end_effector(q_a_);
  const Vector2 xad = J * qd_a_;
  const Vector2 Kb = K_ab_, Kc = K_ac_;
  // x_ri = x_d − Σ K_ij (x_i − x_j)
  const Vector2 xr = xd_pos - Kb.cwiseProduct(xa - xb) - Kc.cwiseProduct(xa - xc);
  EXPECT_LT((sut_->last_step().position - xa).norm(), 1e-15);
  EXPECT_LT((sut_->last_step().reference_q - xr).norm(), 1e-15);
  // ẋ_ri = ẋ_d − Σ K_ij (ẋ_i − ẋ_j) is not logged: it is checked through the closed loop below.
  const Vector2 xrd = xd_vel - Kb.cwiseProduct(xad - xbd) - Kc.cwiseProduct(xad - xcd);
  EXPECT_LT((diag().error - (xr - xa)).norm(), 1e-15);
  // ẍ_ri = ẍ_d + Σ K_ij ẍ_j − (Σ K_ij) ⊙ ẍ_i, resolved with the ẍ_i the controller expects.
  const Vector2 xrdd = xd_acc + Kb.cwiseProduct(xbdd) + Kc.cwiseProduct(xcdd) - (Kb + Kc).cwiseProduct(diag().xdd_expected);
  EXPECT_LT((diag().xdd_ref - xrdd).norm(), 1e-9 * (1.0 + xrdd.norm()));
  // With an exact model and no saturation the closed loop is ë + K_v ė + K_p e = 0 on the
  // coupled reference: ẍ_i = ẍ_ri + K_v (ẋ_ri − ẋ_i) + K_p (x_ri − x_i).
  const Vector2 expect = xrdd + 60.0 * (xrd - xad) + 900.0 * (xr - xa);
  EXPECT_LT((diag().xdd_expected - expect).norm(), 1e-8 * (1.0 + expect.norm()));

  // What "a" publishes: q (3 joints) and x, ẋ, the expected ẍ.
  transport::StateMessage seen;
  net_->deliver_until(2 * kMs);
  ASSERT_TRUE(b_net_->latest_peer_state(0, seen));
  EXPECT_EQ(seen.q.size(), 3);
  ASSERT_EQ(seen.x.size(), 2);
  EXPECT_LT((seen.x - xa).norm(), 1e-15);
  EXPECT_LT((seen.xd - xad).norm(), 1e-15);
  EXPECT_LT((seen.xdd - diag().xdd_expected).norm(), 1e-15);
}

struct BadTaskSample {
  std::string name;
  std::function<void(transport::StateMessage&)> spoil;
  std::uint64_t AgentCounters::*counter;
};

class TaskSpaceAgentRefuses : public TaskSpaceAgent, public ::testing::WithParamInterface<BadTaskSample> {};

TEST_P(TaskSpaceAgentRefuses, APeerWithABadTaskStateIsDroppedAndCounted) {
  make();
  publish_desired(Vector2(0.3, 0.1), Vector2::Zero(), Vector2::Zero());
  auto m = peer("b", 2, Vector2(0.25, 0.15), Vector2::Zero(), Vector2::Zero());
  GetParam().spoil(m);
  b_net_->publish_state(m);
  step_at(kMs);
  step_at(2 * kMs);

  EXPECT_EQ(sut_->counters().*(GetParam().counter), 1U);
  EXPECT_EQ(sut_->counters().samples_accepted, 0U);
  EXPECT_EQ(sut_->last_step().peers_used, 0);
  EXPECT_EQ(sut_->peer_position(0), nullptr);
  EXPECT_TRUE(u_.allFinite());
}

INSTANTIATE_TEST_SUITE_P(
    Samples, TaskSpaceAgentRefuses,
    ::testing::Values(
        // A joint-space peer (no x) in a task-space swarm: a misconfigured robot, not a zero.
        BadTaskSample{"NoX", [](auto& m) { m.x.resize(0); m.xd.resize(0); m.xdd.resize(0); },
                      &AgentCounters::dropped_dimension},
        BadTaskSample{"ThreeCoordinates", [](auto& m) { m.x = Eigen::Vector3d(0.1, 0.2, 0.3); },
                      &AgentCounters::dropped_dimension},
        BadTaskSample{"ShortAcceleration", [](auto& m) { m.xdd = Vector::Zero(1); }, &AgentCounters::dropped_dimension},
        BadTaskSample{"JointVectorsDisagree", [](auto& m) { m.qd = Vector::Zero(3); }, &AgentCounters::dropped_dimension},
        BadTaskSample{"NaNInX", [](auto& m) { m.x[1] = std::numeric_limits<double>::quiet_NaN(); },
                      &AgentCounters::dropped_nonfinite},
        BadTaskSample{"InfInXd", [](auto& m) { m.xd[0] = std::numeric_limits<double>::infinity(); },
                      &AgentCounters::dropped_nonfinite},
        BadTaskSample{"NaNInQ", [](auto& m) { m.q[0] = std::numeric_limits<double>::quiet_NaN(); },
                      &AgentCounters::dropped_nonfinite}),
    [](const auto& param_info) { return param_info.param.name; });

TEST_F(TaskSpaceAgent, APeerOnXdIsPredictedAlongTheDesiredHistory) {
  // The `reference` prediction carries a peer's x by x_d(now) − x_d(t_j): a peer 5 ms old that
  // sat on x_d is predicted on the current x_d.
  AgentOptions opt;
  opt.rejoin_blend_s = 0.0;
  make(opt);
  const Vector2 v(0.1, -0.2);
  for (long k = 0; k <= 10; ++k) {
    transport::DesiredMessage d;
    d.sequence = static_cast<std::uint64_t>(k + 1);
    d.source_time = k * kMs;
    const Vector x = Vector2(0.3, 0.1) + v * (static_cast<double>(k) * 1e-3);
    d.q = x;
    d.qd = v;
    d.qdd = Vector2::Zero();
    net_->coordinator().publish_desired(d);
    if (k == 5) {
      auto m = peer("b", 2, x, v, Vector2::Zero());
      m.source_time = k * kMs;
      b_net_->publish_state(m);
    }
    step_at(k * kMs);
  }
  ASSERT_NE(sut_->peer_position(0), nullptr);
  EXPECT_LT((*sut_->peer_position(0) - sut_->last_step().desired_q).norm(), 1e-15);
  EXPECT_EQ(sut_->peer_age(0), 5 * kMs);
}

TEST_F(TaskSpaceAgent, GainsAndTrajectoryMustBeInTheTaskPlane) {
  net_ = std::make_unique<transport::SimNetwork>(1, 0.5);
  a_net_ = net_->connect("a", {"b"});
  EXPECT_THROW(Agent(clock_, *a_net_, redundant_tracker(), std::vector<Vector>{Vector::Ones(3)}, AgentOptions{}),
               std::invalid_argument);
  control::SinusoidTrajectory joint3(Vector::Zero(3), Vector::Ones(3), Vector::Ones(3), Vector::Zero(3));
  try {
    Agent bad(clock_, *a_net_, redundant_tracker(), std::vector<Vector>{Vector::Ones(2)}, AgentOptions{}, joint3.clone());
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory has 3 coordinates, the task-space coupling 2"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace robosync::agent
