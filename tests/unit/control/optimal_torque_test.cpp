// OptimalTorqueController (seed C): the pseudo-inverse, eq. (19), the k_n schedule (28), the
// null-space energy under eq. (25), saturation, closed-loop tracking for the redundant arm and
// the SCARA, and the constructor's refusals.

#include "robosync/control/optimal_torque.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <limits>
#include <random>

#include "robosync/control/trajectory.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/plants/simulator.hpp"

namespace robosync::control {
namespace {

using Gamma = Eigen::Matrix<double, 2, Eigen::Dynamic>;
using TallN2 = Eigen::Matrix<double, Eigen::Dynamic, 2>;

/// Γ = J M⁻¹ straight from the model (a second derivation next to the controller's M⁻¹Jᵀ).
Gamma gamma_of(const plants::RigidBodyModel& model, const Vector& q) {
  const int n = model.dof();
  Matrix M(n, n);
  plants::TaskJacobian J(2, n);
  model.mass_matrix(q, M);
  model.jacobian(q, J);
  return J * M.inverse();
}

Vector random_vector(std::mt19937& rng, int n, double half_width) {
  std::uniform_real_distribution<double> d(-half_width, half_width);
  Vector v(n);
  for (int k = 0; k < n; ++k) v[k] = d(rng);
  return v;
}

/// A random state away from the arm's singularities (every relative joint at least 0.2 rad from
/// 0 and π), so cond(Γ) stays moderate.
Vector random_regular_q(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> mag(0.2, 2.9);
  std::bernoulli_distribution sign(0.5);
  Vector q = random_vector(rng, n, 3.0);
  for (int k = 1; k < n; ++k) q[k] = (sign(rng) ? 1.0 : -1.0) * mag(rng);
  return q;
}

OptimalTorqueParams seed_params(bool null_space) {
  OptimalTorqueParams p;
  p.tau_max = Eigen::Vector3d(200.0, 50.0, 10.0);
  if (null_space) p.null_space = NullSpaceSchedule{1.0, 2.0, 20.0};
  return p;
}

TEST(TaskPseudoInverse, MoorePenroseIsARightInverseOfGammaOnRandomRegularStates) {
  std::mt19937 rng(7);
  for (const plants::PlanarArm& arm : {plants::make_seed_c_redundant_arm(), plants::make_seed_b_scara()}) {
    const int n = arm.dof();
    TallN2 pinv(n, 2);
    for (int trial = 0; trial < 200; ++trial) {
      const Gamma G = gamma_of(arm, random_regular_q(rng, n));
      double smin = 0.0, smax = 0.0;
      const double lambda2 = task_pseudo_inverse(G, {PseudoInverseKind::MoorePenrose, 1e-3}, pinv, smin, smax);
      EXPECT_EQ(lambda2, 0.0);
      EXPECT_LT(((G * pinv) - Eigen::Matrix2d::Identity()).norm(), 1e-10) << arm.describe();
      const Matrix N = Matrix::Identity(n, n) - pinv * G;
      EXPECT_LT((N * N - N).norm(), 1e-10) << "I - Γ#Γ is a projector";
      EXPECT_LT((N - N.transpose()).norm(), 1e-10) << "and an orthogonal one";
    }
  }
}

TEST(TaskPseudoInverse, DampedEqualsMoorePenroseAwayFromSingularities) {
  std::mt19937 rng(11);
  const plants::PlanarArm arm = plants::make_seed_c_redundant_arm();
  TallN2 mp(3, 2), dls(3, 2);
  for (int trial = 0; trial < 200; ++trial) {
    const Gamma G = gamma_of(arm, random_regular_q(rng, 3));
    double smin = 0.0, smax = 0.0;
    task_pseudo_inverse(G, {PseudoInverseKind::MoorePenrose, 1e-3}, mp, smin, smax);
    ASSERT_GT(smin / smax, 1e-3) << "the sample was meant to be regular";
    EXPECT_EQ(task_pseudo_inverse(G, {PseudoInverseKind::DampedLeastSquares, 1e-3}, dls, smin, smax), 0.0);
    EXPECT_LT((mp - dls).norm(), 1e-12 * mp.norm());
  }
}

TEST(TaskPseudoInverse, DampedStaysBoundedNearASingularConfigurationWhereMoorePenroseBlowsUp) {
  const plants::PlanarArm arm = plants::make_seed_c_redundant_arm();
  constexpr double ratio = 1e-3;
  TallN2 mp(3, 2), dls(3, 2);
  double previous_norm = 0.0, bound = 0.0;
  // Stretching out (q2, q3 → 0) is the arm's boundary singularity: σ_min(Γ) → 0. At 1e-8 the
  // undamped inverse is lost to round-off (σ_min² under ε_mach σ_max²); the damped one is not.
  for (const double bend : {1e-2, 1e-3, 1e-4, 1e-5, 1e-8}) {
    const Gamma G = gamma_of(arm, Eigen::Vector3d(0.3, bend, bend));
    double smin = 0.0, smax = 0.0;
    task_pseudo_inverse(G, {PseudoInverseKind::MoorePenrose, ratio}, mp, smin, smax);
    const double lambda2 = task_pseudo_inverse(G, {PseudoInverseKind::DampedLeastSquares, ratio}, dls, smin, smax);
    bound = 1.0 / (ratio * smax);
    EXPECT_TRUE(dls.allFinite());
    EXPECT_LE(dls.norm(), bound * (1.0 + 1e-9)) << "bend " << bend;
    EXPECT_EQ(lambda2 > 0.0, smin < ratio * smax) << "damping acts exactly below the threshold";
    if (bend < 1e-6) continue;
    EXPECT_GE(mp.norm(), previous_norm) << "Moore-Penrose grows towards the singularity";
    previous_norm = mp.norm();
  }
  EXPECT_GT(previous_norm, 10.0 * bound) << "the undamped inverse at bend 1e-5";
}

TEST(TaskPseudoInverse, DampingIsContinuousAcrossItsThreshold) {
  // Just above and just below σ_min = ε the damped inverse differs by O(the step), not a jump.
  const Gamma G0 = (Gamma(2, 3) << 1.0, 0.0, 0.5, 0.0, 1.0, 0.0).finished();
  TallN2 above(3, 2), below(3, 2);
  double smin = 0.0, smax = 0.0;
  const PseudoInverseOptions o{PseudoInverseKind::DampedLeastSquares, 0.1};
  Gamma Ga = G0, Gb = G0;
  task_pseudo_inverse(G0, o, above, smin, smax);
  const double eps = 0.1 * smax;
  Ga.row(1) *= (eps * (1.0 + 1e-7)) / smin;
  Gb.row(1) *= (eps * (1.0 - 1e-7)) / smin;
  EXPECT_EQ(task_pseudo_inverse(Ga, o, above, smin, smax), 0.0);
  EXPECT_GT(task_pseudo_inverse(Gb, o, below, smin, smax), 0.0);
  EXPECT_LT((above - below).norm(), 1e-5 * above.norm());
}

TEST(OptimalTorque, OptimalTorqueDoesNoWorkOnTheNullSpaceVelocityEq19) {
  std::mt19937 rng(19);
  for (const PseudoInverseKind kind : {PseudoInverseKind::MoorePenrose, PseudoInverseKind::DampedLeastSquares}) {
    OptimalTorqueParams p = seed_params(true);
    p.pinv.kind = kind;
    OptimalTorqueController sut(plants::make_seed_c_redundant_arm().clone(), p);
    auto diag = sut.make_diagnostics();
    Vector u(3);
    for (int trial = 0; trial < 200; ++trial) {
      const Vector q = random_regular_q(rng, 3), qd = random_vector(rng, 3, 3.0);
      const TaskReference ref{Vector2(0.4, 0.1) + random_vector(rng, 2, 0.1), random_vector(rng, 2, 1.0),
                              random_vector(rng, 2, 10.0), Vector2::Zero()};
      ASSERT_EQ(sut.update(ref, q, qd, u, diag), OptimalTorqueStatus::Ok);
      const double scale = diag.qd_null.norm() * diag.tau_star.norm();
      EXPECT_LE(std::abs(diag.qd_null.dot(diag.tau_star)), 1e-10 * scale);
      // The damping torque (I − Γ#Γ)τ_n leaves the task acceleration alone: Γ (I − Γ#Γ) τ_n = 0.
      EXPECT_LT((gamma_of(sut.model(), q) * diag.tau_null).norm(), 1e-9 * std::max(1.0, diag.tau_null.norm()));
    }
  }
}

TEST(OptimalTorque, Eq19HoldsEvenWhereTheDampedInverseActs) {
  OptimalTorqueController sut(plants::make_seed_c_redundant_arm().clone(), seed_params(false));
  auto diag = sut.make_diagnostics();
  Vector u(3);
  const TaskReference ref{Vector2(0.69, 0.01), Vector2(0.1, -0.2), Vector2(1.0, 2.0), Vector2::Zero()};
  ASSERT_EQ(sut.update(ref, Eigen::Vector3d(0.0, 1e-5, -1e-5), Eigen::Vector3d(0.3, -0.5, 0.9), u, diag),
            OptimalTorqueStatus::Ok);
  ASSERT_GT(diag.damping, 0.0) << "the state was meant to be near-singular";
  EXPECT_LE(std::abs(diag.qd_null.dot(diag.tau_star)), 1e-10 * diag.qd_null.norm() * diag.tau_star.norm());
  EXPECT_TRUE(u.allFinite());
}

TEST(NullSpaceSchedule, HasThreeBranchesAndIsContinuous) {
  const NullSpaceSchedule s{1.0, 2.0, 20.0};
  EXPECT_EQ(null_space_gain(s, 0.0), 0.0);
  EXPECT_EQ(null_space_gain(s, 1.0), 0.0) << "K_s <= Ks0: the optimal torque is kept";
  EXPECT_DOUBLE_EQ(null_space_gain(s, 1.5), 10.0) << "linear in between";
  EXPECT_DOUBLE_EQ(null_space_gain(s, 2.0), 20.0);
  EXPECT_EQ(null_space_gain(s, 7.0), 20.0) << "saturates at k0 above Ks1";
  constexpr double h = 1e-9;
  for (const double edge : {s.ks0, s.ks1}) {
    EXPECT_NEAR(null_space_gain(s, edge - h), null_space_gain(s, edge + h), 20.0 * 2.0 * h / (s.ks1 - s.ks0) + 1e-12);
  }
  double previous = -1.0;
  for (double ks = 0.0; ks < 3.0; ks += 0.01) {
    EXPECT_GE(null_space_gain(s, ks), previous) << "non-decreasing";
    previous = null_space_gain(s, ks);
  }
}

TEST(OptimalTorque, NullSpaceDampingAloneDrainsTheEnergyAtTheRateOfEq27) {
  // Arrange: a horizontal frictionless arm moving purely in N(Γ), driven by (I − Γ#Γ)τ_n alone.
  const plants::PlanarArm arm = plants::make_seed_c_redundant_arm();
  OptimalTorqueParams p;
  p.null_space = NullSpaceSchedule{0.0, 1e-9, 5.0};  // k_n = k0 whenever K_s > 1e-9 J
  OptimalTorqueController sut(arm.clone(), p);
  auto diag = sut.make_diagnostics();
  Vector u(3);
  const Vector q0 = Eigen::Vector3d(0.5, 1.0, -0.8);
  // q̇ = q̇_n: project a velocity with the controller's own projector.
  ASSERT_EQ(sut.update(TaskReference{}, q0, Eigen::Vector3d(1.0, -2.0, 3.0), u, diag), OptimalTorqueStatus::Ok);
  const Vector qd0 = diag.qd_null;
  constexpr double dt = 1e-4;
  plants::PlantSimulator plant(arm.clone(), plants::JointState{q0, qd0}, 1);
  plants::DynamicsWorkspace ws(3);

  // Act and assert: K̇ at t0 is −k_n q̇_nᵀ M q̇_n, and both K and K_s only decrease.
  ASSERT_EQ(sut.update(TaskReference{}, q0, qd0, u, diag), OptimalTorqueStatus::Ok);
  const double ks0 = diag.ks;
  EXPECT_NEAR(ks0, plants::kinetic_energy(arm, q0, qd0, ws), 1e-12 * ks0) << "q̇ = q̇_n: K = K_s";
  const double predicted_rate = -diag.kn * 2.0 * diag.ks;  // −k_n q̇_nᵀ M q̇_n = −2 k_n K_s
  double previous_k = plant.energy(), previous_ks = ks0;
  for (int k = 0; k < 2000; ++k) {
    const auto& st = plant.state();
    ASSERT_EQ(sut.update(TaskReference{}, st.q, st.qd, u, diag), OptimalTorqueStatus::Ok);
    u = diag.tau_null;  // no optimal torque: τ = (I − Γ#Γ) τ_n only (input gain 1)
    if (k == 0) previous_ks = diag.ks;
    EXPECT_LE(diag.ks, previous_ks * (1.0 + 1e-9)) << "K_s rose at step " << k;
    previous_ks = diag.ks;
    plant.advance(u, dt);
    if (k == 0) {
      EXPECT_NEAR((plant.energy() - previous_k) / dt, predicted_rate, 1e-2 * std::abs(predicted_rate));
    }
    EXPECT_LE(plant.energy(), previous_k * (1.0 + 1e-12)) << "K rose at step " << k;
    previous_k = plant.energy();
  }
  EXPECT_LT(previous_ks, 0.5 * ks0) << "0.2 s at k_n = 5/s drains most of it";
}

TEST(OptimalTorque, SaturationClampsEachJointAndIsCounted) {
  OptimalTorqueParams p = seed_params(false);
  p.tau_max = Eigen::Vector3d(1e-3, std::numeric_limits<double>::infinity(), 2e-3);
  OptimalTorqueController sut(plants::make_seed_c_redundant_arm().clone(), p);
  auto diag = sut.make_diagnostics();
  Vector u(3);
  const Vector q = Eigen::Vector3d(1.5, -1.2, -0.6);
  const TaskReference far{sut.model().end_effector(q) + Vector2(0.05, -0.05), Vector2::Zero(), Vector2::Zero(),
                          Vector2::Zero()};

  ASSERT_EQ(sut.update(far, q, Vector::Zero(3), u, diag), OptimalTorqueStatus::Ok);

  EXPECT_EQ(diag.saturated_joints, 2);
  EXPECT_TRUE(diag.saturated);
  EXPECT_EQ(std::abs(diag.tau[0]), 1e-3);
  EXPECT_EQ(std::abs(diag.tau[2]), 2e-3);
  EXPECT_EQ(diag.tau[1], diag.tau_star[1] + diag.tau_null[1]) << "the unlimited joint is untouched";
  EXPECT_GT(std::abs(diag.tau_star[0]), 1e-3);
  EXPECT_EQ(u, diag.tau) << "input gain 1";
}

/// Closed loop on a straight task-space line from the arm's own start point (so no inverse
/// kinematics is needed): returns the largest task error and K_s and the saturated share.
struct LoopResult {
  double max_error = 0.0;
  double max_ks = 0.0;
  long saturated_steps = 0;
};

LoopResult track_line(const plants::PlanarArm& arm, const Vector& q0, const Vector2& delta, double speed,
                      const OptimalTorqueParams& p) {
  OptimalTorqueController sut(arm.clone(), p);
  plants::PlantSimulator plant(arm.clone(), plants::JointState{q0, Vector::Zero(arm.dof())}, 4);
  const Vector2 start = arm.end_effector(q0);
  const TrapezoidalLineTrajectory line(start, start + delta, speed, 0.1);
  TrajectorySample s = line.make_sample();
  auto diag = sut.make_diagnostics();
  Vector u(arm.dof());
  LoopResult r;
  for (int k = 0; k <= static_cast<int>((line.duration() + 0.2) / 1e-3); ++k) {
    line.evaluate(k * 1e-3, s);
    EXPECT_EQ(sut.update(TaskReference{s.pos, s.vel, s.acc, Vector2::Zero()}, plant.state().q, plant.state().qd, u, diag),
              OptimalTorqueStatus::Ok);
    r.max_error = std::max(r.max_error, diag.error.norm());
    r.max_ks = std::max(r.max_ks, diag.ks);
    r.saturated_steps += diag.saturated ? 1 : 0;
    plant.advance(u, 1e-3);
  }
  return r;
}

TEST(OptimalTorque, ClosedLoopTracksALineWithNullSpaceDamping) {
  const LoopResult r = track_line(plants::make_seed_c_redundant_arm(), Eigen::Vector3d(1.2, -1.0, -0.7),
                                  Vector2(0.0, -0.5), 1.0, seed_params(true));
  EXPECT_LT(r.max_error, 1e-4);
  EXPECT_EQ(r.saturated_steps, 0);
  EXPECT_LT(r.max_ks, 2.0 * 1.2) << "the schedule holds K_s near [Ks0, Ks1]";
}

TEST(OptimalTorque, TwoDofScaraHasNoNullSpaceAndTracksALine) {
  // Seed B's SCARA: non-redundant, with friction and an actuator gain (u = τ ./ K).
  const plants::PlanarArm scara = plants::make_seed_b_scara();
  OptimalTorqueParams p;
  p.kp = Vector2::Constant(400.0);
  p.kv = Vector2::Constant(40.0);
  p.null_space = NullSpaceSchedule{};
  OptimalTorqueController sut(scara.clone(), p);
  auto diag = sut.make_diagnostics();
  Vector u(2);
  const Vector q = Eigen::Vector2d(0.3, 1.2), qd = Eigen::Vector2d(0.4, -0.7);
  ASSERT_EQ(sut.update(TaskReference{Vector2(0.3, 0.1), Vector2::Zero(), Vector2::Zero(), Vector2::Zero()}, q, qd, u,
                       diag),
            OptimalTorqueStatus::Ok);
  EXPECT_LT(diag.qd_null.norm(), 1e-12);
  EXPECT_LT(diag.ks, 1e-20);
  EXPECT_EQ(diag.kn, 0.0);
  const Gamma G = gamma_of(scara, q);
  const Matrix G2 = G;
  EXPECT_LT((diag.tau_star - G2.inverse() * diag.xdd_star).norm(), 1e-9 * diag.tau_star.norm()) << "Γ# = Γ⁻¹";
  EXPECT_LT((u.cwiseProduct(scara.input_gain()) - diag.tau).norm(), 1e-12);

  const LoopResult r = track_line(scara, Eigen::Vector2d(0.3, 1.2), Vector2(-0.1, -0.1), 0.3, p);
  EXPECT_LT(r.max_error, 1e-3);
}

TEST(OptimalTorque, ExpectedAccelerationMatchesThePlantAndResolvesTheOwnAccelerationGain) {
  // With S = own_accel_gain the reference is ẍ_r = ẍ_base − S ẍ: the resolved ẍ_r and the
  // predicted ẍ must satisfy it, and the predicted q̈ is the plant's forward dynamics under u.
  const plants::PlanarArm arm = plants::make_seed_c_redundant_arm();
  OptimalTorqueController sut(arm.clone(), seed_params(true));
  auto diag = sut.make_diagnostics();
  Vector u(3), qdd(3);
  plants::DynamicsWorkspace ws(3);
  const Vector q = Eigen::Vector3d(1.4, -1.1, -0.5), qd = Eigen::Vector3d(0.2, -0.3, 0.4);
  const TaskReference ref{arm.end_effector(q) + Vector2(1e-4, -2e-4), Vector2(0.1, -0.4), Vector2(2.0, -1.0),
                          Vector2(0.5, 1.5)};
  ASSERT_EQ(sut.update(ref, q, qd, u, diag), OptimalTorqueStatus::Ok);
  ASSERT_FALSE(diag.saturated);
  plants::forward_dynamics(arm, q, qd, u, qdd, ws);
  EXPECT_LT((qdd - diag.qdd_expected).norm(), 1e-9 * qdd.norm());
  EXPECT_LT((diag.xdd_ref - (ref.xdd - ref.own_accel_gain.cwiseProduct(diag.xdd_expected))).norm(), 1e-8);
}

TEST(OptimalTorque, BadInputIsRefusedWithZeroCommand) {
  OptimalTorqueController sut(plants::make_seed_c_redundant_arm().clone(), seed_params(true));
  auto diag = sut.make_diagnostics();
  Vector u = Vector::Ones(3);
  EXPECT_EQ(sut.update(TaskReference{}, Vector::Zero(2), Vector::Zero(3), u, diag), OptimalTorqueStatus::BadInput);
  EXPECT_EQ(u, Vector::Zero(3));
  const Vector nan_q = Eigen::Vector3d(0.1, std::nan(""), 0.2);
  EXPECT_EQ(sut.update(TaskReference{}, nan_q, Vector::Zero(3), u, diag), OptimalTorqueStatus::BadInput);
  TaskReference bad;
  bad.xdd.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(sut.update(bad, Vector::Ones(3), Vector::Zero(3), u, diag), OptimalTorqueStatus::BadInput);
}

TEST(OptimalTorque, UndampedInverseAtAnExactSingularityReportsNonFiniteOutputWhereTheDampedOneStaysFinite) {
  // The SCARA stretched straight along x: the first row of J is exactly zero, σ_min(Γ) = 0.
  const TaskReference ref{Vector2(0.5, 0.0), Vector2::Zero(), Vector2::Zero(), Vector2::Zero()};
  OptimalTorqueParams p;
  p.pinv.kind = PseudoInverseKind::MoorePenrose;
  OptimalTorqueController undamped(plants::make_seed_b_scara().clone(), p);
  p.pinv.kind = PseudoInverseKind::DampedLeastSquares;
  OptimalTorqueController damped(plants::make_seed_b_scara().clone(), p);
  auto diag = undamped.make_diagnostics();
  Vector u(2);

  EXPECT_EQ(undamped.update(ref, Vector::Zero(2), Vector::Zero(2), u, diag), OptimalTorqueStatus::NonFiniteOutput);
  EXPECT_EQ(u, Vector::Zero(2));
  EXPECT_EQ(damped.update(ref, Vector::Zero(2), Vector::Zero(2), u, diag), OptimalTorqueStatus::Ok);
  EXPECT_TRUE(u.allFinite());
  EXPECT_GT(diag.damping, 0.0);
}

void expect_refused(const OptimalTorqueParams& p, const std::string& needle,
                    std::unique_ptr<plants::RigidBodyModel> model = plants::make_seed_c_redundant_arm().clone()) {
  try {
    OptimalTorqueController sut(std::move(model), p);
    ADD_FAILURE() << "accepted; expected a refusal mentioning '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(OptimalTorque, InvalidParametersAreRefusedNamingTheParameterAndRange) {
  OptimalTorqueParams p = seed_params(true);
  p.kp[1] = 0.0;
  expect_refused(p, "kp[1] = 0 must be finite and > 0");
  p = seed_params(true);
  p.kv[0] = std::nan("");
  expect_refused(p, "kv[0]");
  p = seed_params(true);
  p.tau_max = Eigen::Vector2d(1.0, 1.0);
  expect_refused(p, "tau_max has 2 entries, expected 0 (no limits) or the model's dof = 3");
  p = seed_params(true);
  p.tau_max[2] = 0.0;
  expect_refused(p, "tau_max[2] (joint 3) = 0 N m must be > 0");
  p = seed_params(true);
  p.null_space->ks0 = -0.1;
  expect_refused(p, "null_space.ks0 = -0.1 J must be finite and >= 0");
  p = seed_params(true);
  p.null_space->ks1 = 1.0;
  expect_refused(p, "null_space.ks1 = 1 J must be finite and > ks0 = 1");
  p = seed_params(true);
  p.null_space->k0 = -1.0;
  expect_refused(p, "null_space.k0 = -1 1/s must be finite and >= 0");
  p = seed_params(true);
  p.pinv.singular_ratio = 1.0;
  expect_refused(p, "pinv.singular_ratio = 1 must be in (0, 1)");
  expect_refused(seed_params(true), "the model must not be null", nullptr);
  expect_refused(OptimalTorqueParams{}, "needs dof >= 2",
                 std::make_unique<plants::PlanarArm>(std::vector<plants::PlanarLink>{plants::PlanarLink::uniform_rod(0.5, 1.0)},
                                                     plants::Plane::Horizontal));
}

}  // namespace
}  // namespace robosync::control
