#include "robosync/control/pd_plus.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "robosync/control/coupling.hpp"
#include "robosync/control/metrics.hpp"
#include "robosync/control/trajectory.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/plants/simulator.hpp"

namespace robosync::control {
namespace {

using plants::PlanarArm;
using plants::PlanarLink;

// ---------------------------------------------------------------------------------------------
// The plants every PD+ test runs on.

PlanarArm make_two_link_vertical() {
  PlanarLink a = PlanarLink::uniform_rod(0.5, 2.0);
  a.friction = 0.2;
  PlanarLink b = PlanarLink::uniform_rod(0.4, 1.0);
  b.friction = 0.1;
  return PlanarArm({a, b}, plants::Plane::Vertical, 9.81);
}

struct PlantCase {
  std::string name;
  std::function<PlanarArm()> make;
  /// Sampling number δ = dt λ_max(M⁻¹(B + K_d)) the PD gains are designed for (see gains_for).
  double delta = 0.2;
  friend std::ostream& operator<<(std::ostream& os, const PlantCase& c) { return os << c.name; }
};

std::vector<PlantCase> plant_cases() {
  // The redundant arm's M⁻¹ diag(M) spreads over 0.4 … 13.4, so its slow mode needs a larger δ.
  return {{"TwoLinkVertical", make_two_link_vertical, 0.2},
          {"SeedBScara", plants::make_seed_b_scara, 0.2},
          {"ThreeLinkRedundant", plants::make_seed_c_redundant_arm, 0.4}};
}

/// q_d(t): a different sinusoid per joint.
SinusoidTrajectory desired_for(int n) {
  Vector off(n), amp(n), f(n), ph(n);
  for (int k = 0; k < n; ++k) {
    off[k] = 0.4 - 0.3 * k;
    amp[k] = 0.4 - 0.08 * k;
    f[k] = 0.3 - 0.05 * k;
    ph[k] = 0.7 * k;
  }
  return SinusoidTrajectory(off, amp, f, ph);
}

constexpr double kDt = 1e-3;  // control period = integration step (RK4, ZOH)

/// Largest eigenvalue of M⁻¹ diag(d) at q (real and positive: M is SPD, d > 0).
double largest_eigenvalue(const PlanarArm& arm, const Vector& q, const Vector& d) {
  Matrix M(arm.dof(), arm.dof());
  arm.mass_matrix(q, M);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Matrix> es(Matrix(d.asDiagonal()), M, Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff();
}

/// The closed loop is M s̈ + (C + B + K_d) ṡ + K_p s = 0. With m = diag M(q0): kp = ω² m and
/// kd = 2ω m − B (at least 0.2 ω m), so B + K_d = 2ω m and the sampling number of the fastest
/// mode, δ = dt λ_max(M⁻¹(B + K_d)) = 2ω dt λ_max(M⁻¹ m), equals `delta` (ω is chosen for it).
struct Gains {
  Vector kp, kd;
  double omega = 0.0;
  double delta = 0.0;  // dt λ_max(M⁻¹(B + K_d)), measured after the clamp
};
Gains gains_for(const PlanarArm& arm, const Vector& q0, double delta = 0.2) {
  Matrix M(arm.dof(), arm.dof());
  arm.mass_matrix(q0, M);
  const Vector m = M.diagonal();
  const double omega = delta / (2.0 * kDt * largest_eigenvalue(arm, q0, m));
  Gains g;
  g.kp = omega * omega * m;
  g.kd = (2.0 * omega * m - arm.viscous_friction()).cwiseMax(0.2 * omega * m);
  g.omega = omega;
  g.delta = kDt * largest_eigenvalue(arm, q0, arm.viscous_friction() + g.kd);
  return g;
}

/// Previous mode, own recursion only (peers exact): a mode of M⁻¹(B + K_d) with sampling number δ
/// crosses the unit circle at z = −1 when S = (2 − δ)/(2 + δ) (docs/control.md).
double predicted_previous_limit(double delta) { return (2.0 - delta) / (2.0 + delta); }

// ---------------------------------------------------------------------------------------------
// A swarm simulated in the test loop: each step every robot builds its reference from the
// others' current q, q̇ and the q̈ they published at the previous step (Jacobi order, as
// distributed agents would), then all plants advance by one control period (RK4, ZOH).

struct SwarmResult {
  bool diverged = false;
  double final_sync = 0.0;
  double final_tracking = 0.0;   // max over robots
  double late_sync = 0.0;        // max over the last `late` seconds
  double late_tracking = 0.0;
  double settle_time = 0.0;      // last time any error was ≥ tolerance
  double max_accel = 0.0;        // largest |q̈| seen (the Previous-mode recursion)
  // The acceleration recursion shows as a component alternating at the sampling rate: its size
  // is |q̈[k] − q̈[k−1]| (a smooth q̈ changes by only dt·jerk ≈ 0.01 rad/s² per step).
  double early_alt = 0.0;  // largest |Δq̈| over [0.5 s, 1 s)
  double late_alt = 0.0;   // largest |Δq̈| over the last second
  /// The recursion grows (or the run blew up): the alternating part is larger late than early.
  [[nodiscard]] bool growing() const { return diverged || late_alt > std::max(early_alt, 0.05); }
};

void record_accel(SwarmResult& r, double t, double duration, const Vector& a, Vector& previous) {
  r.max_accel = std::max(r.max_accel, a.cwiseAbs().maxCoeff());
  const double alt = (a - previous).cwiseAbs().maxCoeff();
  previous = a;
  if (t >= 0.5 && t < 1.0) r.early_alt = std::max(r.early_alt, alt);
  if (t >= duration - 1.0) r.late_alt = std::max(r.late_alt, alt);
}

struct SwarmSetup {
  PlantCase plant;
  CouplingGraph graph;
  AccelerationSource source = AccelerationSource::Implicit;
  double duration = 5.0;
  double late = 1.0;
  double tolerance = 1e-4;
  double dt = kDt;
  unsigned seed = 1;
  /// Peers that never answer: treated as absent by every robot (their slot weight stays 0).
  std::function<bool(int robot, int peer, double t)> peer_present = [](int, int, double) { return true; };
};

SwarmResult simulate_swarm(const SwarmSetup& setup) {
  const PlanarArm arm = setup.plant.make();
  const int n = arm.dof();
  const int p = setup.graph.robots();
  const SinusoidTrajectory desired = desired_for(n);
  TrajectorySample d = desired.make_sample();
  desired.evaluate(0.0, d);
  const Gains g = gains_for(arm, d.pos, setup.plant.delta);

  std::mt19937 rng(setup.seed);
  std::uniform_real_distribution<double> dq(-0.3, 0.3), dv(-0.5, 0.5);
  std::vector<std::unique_ptr<plants::PlantSimulator>> sims;
  std::vector<std::unique_ptr<PdPlusController>> ctrls;
  std::vector<CoupledReferenceBuilder> builders;
  std::vector<std::vector<int>> peer_ids;
  std::vector<CoupledReference> refs;
  std::vector<Vector> u(p, Vector::Zero(n)), qdd_pub(p, Vector::Zero(n)), qdd_new(p, Vector::Zero(n));
  std::vector<Vector> snap_q(p), snap_qd(p), qdd_prev(p, Vector::Zero(n));
  for (int i = 0; i < p; ++i) {
    plants::JointState x0{d.pos, Vector::Zero(n)};
    for (int k = 0; k < n; ++k) {
      x0.q[k] += dq(rng);
      x0.qd[k] = dv(rng);
    }
    sims.push_back(std::make_unique<plants::PlantSimulator>(arm.clone(), x0));
    ctrls.push_back(std::make_unique<PdPlusController>(arm.clone(), g.kp, g.kd, setup.source));
    std::vector<Vector> gains;
    peer_ids.push_back(setup.graph.peers_of(i));
    for (int j : peer_ids.back()) gains.push_back(*setup.graph.gain(i, j));
    builders.emplace_back(n, std::move(gains), MissingPeerPolicy::Drop);
    refs.emplace_back(n);
  }
  SwarmMetrics metrics(setup.graph);
  std::vector<Vector> desired_all(p, d.pos);

  SwarmResult r;
  const long steps = std::lround(setup.duration / setup.dt);
  const long late_from = std::lround((setup.duration - setup.late) / setup.dt);
  std::vector<PeerInput> inputs;
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * setup.dt;
    desired.evaluate(t, d);
    for (int i = 0; i < p; ++i) {
      snap_q[i] = sims[i]->state().q;
      snap_qd[i] = sims[i]->state().qd;
      desired_all[i] = d.pos;
    }
    metrics.add(snap_q, desired_all);
    double tracking = 0.0;
    for (int i = 0; i < p; ++i) tracking = std::max(tracking, metrics.last_tracking(i));
    const double sync = metrics.swarm_sync().final;
    if (!std::isfinite(tracking) || tracking > 1e3) {
      r.diverged = true;
      break;
    }
    if (k >= late_from) {
      r.late_sync = std::max(r.late_sync, sync);
      r.late_tracking = std::max(r.late_tracking, tracking);
    }
    if (sync >= setup.tolerance || tracking >= setup.tolerance) r.settle_time = t + setup.dt;
    r.final_sync = sync;
    r.final_tracking = tracking;
    if (k == steps) break;

    for (int i = 0; i < p; ++i) {
      inputs.clear();
      for (int j : peer_ids[i]) {
        const double w = setup.peer_present(i, j, t) ? 1.0 : 0.0;
        inputs.push_back(PeerInput{&snap_q[j], &snap_qd[j], &qdd_pub[j], w});
      }
      builders[i].compute(d.pos, d.vel, d.acc, snap_q[i], snap_qd[i], inputs, refs[i]);
      const ControlInput in{t, &snap_q[i], &snap_qd[i], &sims[i]->acceleration(), &refs[i]};
      if (ctrls[i]->update(in, u[i], qdd_new[i]) != ControlStatus::Ok) r.diverged = true;
      record_accel(r, t, setup.duration, sims[i]->acceleration(), qdd_prev[i]);
    }
    if (r.diverged || r.max_accel > 1e7) {
      r.diverged = true;
      break;
    }
    for (int i = 0; i < p; ++i) {
      sims[i]->advance(u[i], setup.dt);
      qdd_pub[i] = qdd_new[i];
    }
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// (1) One robot, no peers, exact model.

std::string plant_case_name(const ::testing::TestParamInfo<PlantCase>& param_info) {
  return param_info.param.name;
}

class PdPlusOnEveryPlant : public ::testing::TestWithParam<PlantCase> {};

TEST_P(PdPlusOnEveryPlant, SingleRobotDrivesTheSlidingErrorToZeroAndTracks) {
  // Arrange
  const PlanarArm arm = GetParam().make();
  const int n = arm.dof();
  const SinusoidTrajectory desired = desired_for(n);
  TrajectorySample d = desired.make_sample();
  desired.evaluate(0.0, d);
  const Gains g = gains_for(arm, d.pos, GetParam().delta);
  PdPlusController sut(arm.clone(), g.kp, g.kd);
  plants::JointState x0{d.pos + Vector::Constant(n, 0.25), Vector::Constant(n, -0.3)};
  plants::PlantSimulator sim(arm.clone(), x0);
  CoupledReferenceBuilder builder(n, {}, MissingPeerPolicy::Drop);
  CoupledReference ref(n);
  Vector u(n), qdd(n);
  const double dt = 1e-3;
  double s_norm = 0.0;
  double tracking = 0.0;
  double initial_s = 0.0;
  // Act
  for (int k = 0; k <= 5000; ++k) {
    const double t = k * dt;
    desired.evaluate(t, d);
    const Vector q = sim.state().q;
    const Vector qd = sim.state().qd;
    builder.compute(d.pos, d.vel, d.acc, q, qd, {}, ref);
    const ControlInput in{t, &q, &qd, &sim.acceleration(), &ref};
    ASSERT_EQ(sut.update(in, u, qdd), ControlStatus::Ok) << "t = " << t;
    s_norm = (q - ref.q).norm() + (qd - ref.qd).norm();
    if (k == 0) initial_s = s_norm;
    tracking = (q - d.pos).norm();
    sim.advance(u, dt);
  }
  // Assert
  EXPECT_GT(initial_s, 0.3);
  EXPECT_LT(s_norm, 1e-4) << GetParam().name;
  EXPECT_LT(tracking, 1e-4) << GetParam().name;
}

TEST_P(PdPlusOnEveryPlant, ClosedLoopIsTheSeedAErrorEquationAtRandomStates) {
  // With an exact model, q̈ from the plant under u satisfies M s̈ + (C + B + K_d) ṡ + K_p s = 0
  // with s̈ = q̈ − q̈_r (q̈_r as resolved by the controller), in both acceleration modes.
  const PlanarArm arm = GetParam().make();
  const int n = arm.dof();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  auto rnd = [&](double scale) {
    Vector v(n);
    for (int k = 0; k < n; ++k) v[k] = scale * uni(rng);
    return v;
  };
  for (auto source : {AccelerationSource::Implicit, AccelerationSource::Previous}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Vector kp = rnd(50).cwiseAbs() + Vector::Constant(n, 1.0);
      const Vector kd = rnd(10).cwiseAbs() + Vector::Constant(n, 1.0);
      PdPlusController sut(arm.clone(), kp, kd, source);
      const Vector q = rnd(3), qd = rnd(2), qdd_meas = rnd(5);
      const Vector peer_q = rnd(3), peer_qd = rnd(2), peer_qdd = rnd(5);
      const Vector gain = rnd(0.8).cwiseAbs() + Vector::Constant(n, 0.05);
      CoupledReferenceBuilder builder(n, {gain}, MissingPeerPolicy::Drop);
      CoupledReference ref(n);
      const PeerInput peer{&peer_q, &peer_qd, &peer_qdd, 1.0};
      builder.compute(rnd(1), rnd(1), rnd(1), q, qd, std::span<const PeerInput>(&peer, 1), ref);
      Vector u(n), qdd_expected(n);
      ASSERT_EQ(sut.update(ControlInput{0.0, &q, &qd, &qdd_meas, &ref}, u, qdd_expected), ControlStatus::Ok);

      plants::DynamicsWorkspace ws(n);
      Vector qdd_plant(n);
      plants::forward_dynamics(arm, q, qd, u, qdd_plant, ws);
      Matrix M(n, n), C(n, n);
      arm.mass_matrix(q, M);
      arm.coriolis_matrix(q, qd, C);
      const Vector s = q - ref.q, sd = qd - ref.qd;
      const Vector residual = M * (qdd_plant - ref.qdd) + C * sd +
                              (arm.viscous_friction() + kd).cwiseProduct(sd) + kp.cwiseProduct(s);
      EXPECT_LT(residual.norm(), 1e-9 * (1.0 + u.norm())) << "trial " << trial;
      // What the controller reports is what the plant does under u.
      EXPECT_LT((qdd_expected - qdd_plant).norm(), 1e-9 * (1.0 + qdd_plant.norm())) << "trial " << trial;
      if (source == AccelerationSource::Implicit) {
        // The loop is closed: q̈_r was resolved with the q̈ the arm will actually have.
        EXPECT_LT((ref.qdd - (ref.qdd_base - gain.cwiseProduct(qdd_plant))).norm(), 1e-9 * (1.0 + u.norm()));
      } else {
        EXPECT_LT((ref.qdd - (ref.qdd_base - gain.cwiseProduct(qdd_meas))).norm(), 1e-12 * (1.0 + u.norm()));
      }
    }
  }
}

TEST_P(PdPlusOnEveryPlant, RefusesInvalidGainsWithAReason) {
  const PlanarArm arm = GetParam().make();
  const int n = arm.dof();
  const Vector ok = Vector::Ones(n);
  auto message = [&](Vector kp, Vector kd) -> std::string {
    try {
      PdPlusController sut(arm.clone(), std::move(kp), std::move(kd));
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "<no exception>";
  };
  Vector bad = ok;
  bad[n - 1] = -2.0;
  const std::string neg = message(bad, ok);
  EXPECT_NE(neg.find("kp[" + std::to_string(n - 1) + "]"), std::string::npos) << neg;
  EXPECT_NE(neg.find("> 0"), std::string::npos) << neg;
  bad[n - 1] = NAN;
  EXPECT_NE(message(ok, bad).find("kd["), std::string::npos);
  bad[n - 1] = 0.0;
  EXPECT_NE(message(ok, bad).find("kd["), std::string::npos);
  const std::string size = message(Vector::Ones(n + 1), ok);
  EXPECT_NE(size.find("dof = " + std::to_string(n)), std::string::npos) << size;
  EXPECT_THROW(PdPlusController(nullptr, ok, ok), std::invalid_argument);
}

TEST_P(PdPlusOnEveryPlant, ReportsNonFiniteOutputAndLeavesUZero) {
  const PlanarArm arm = GetParam().make();
  const int n = arm.dof();
  for (auto source : {AccelerationSource::Implicit, AccelerationSource::Previous}) {
    PdPlusController sut(arm.clone(), Vector::Ones(n), Vector::Ones(n), source);
    CoupledReference ref(n);
    Vector q = Vector::Zero(n);
    q[0] = NAN;
    const Vector qd = Vector::Zero(n), qdd = Vector::Zero(n);
    Vector u = Vector::Constant(n, 7.0), qdd_expected(n);
    EXPECT_EQ(sut.update(ControlInput{0.0, &q, &qd, &qdd, &ref}, u, qdd_expected), ControlStatus::NonFiniteOutput);
    EXPECT_EQ(u, Vector::Zero(n));
    // A missing input cannot give a finite output either.
    u.setConstant(7.0);
    EXPECT_EQ(sut.update(ControlInput{0.0, &qd, &qd, &qdd, nullptr}, u, qdd_expected), ControlStatus::NonFiniteOutput);
    EXPECT_EQ(u, Vector::Zero(n));
  }
}

TEST_P(PdPlusOnEveryPlant, DividesTheTorqueByTheInputGain) {
  const PlanarArm arm = GetParam().make();
  const int n = arm.dof();
  PdPlusController sut(arm.clone(), Vector::Constant(n, 10.0), Vector::Constant(n, 2.0));
  CoupledReference ref(n);
  ref.q.setConstant(0.1);
  const Vector q = Vector::Constant(n, 0.3), qd = Vector::Constant(n, -0.2);
  Vector u(n), qdd(n), tau(n);
  ASSERT_EQ(sut.update(ControlInput{0.0, &q, &qd, nullptr, &ref}, u, qdd), ControlStatus::Ok);
  plants::DynamicsWorkspace ws(n);
  // τ recomputed from the law with the controller's resolved q̈_r; u = τ ./ K.
  Matrix M(n, n), C(n, n);
  Vector gv(n);
  arm.mass_matrix(q, M);
  arm.coriolis_matrix(q, qd, C);
  arm.gravity(q, gv);
  tau = M * ref.qdd + C * ref.qd + gv + arm.viscous_friction().cwiseProduct(ref.qd) -
        2.0 * (qd - ref.qd) - 10.0 * (q - ref.q);
  EXPECT_LT((u - tau.cwiseQuotient(arm.input_gain())).norm(), 1e-10 * (1.0 + tau.norm()));
  EXPECT_NE(sut.describe().find("implicit"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Plants, PdPlusOnEveryPlant, ::testing::ValuesIn(plant_cases()),
                         plant_case_name);

// ---------------------------------------------------------------------------------------------
// (2) Swarms: sync and tracking both converge.

struct GraphCase {
  std::string name;
  std::function<CouplingGraph(int dof)> make;
  AccelerationSource source;
  friend std::ostream& operator<<(std::ostream& os, const GraphCase& c) { return os << c.name; }
};

/// 1e-4 rad, plus the steady bias the one-step-old peer accelerations leave in q̈_r (a term
/// Σ K_ij (q̈_j[k−1] − q̈_j[k]) ≈ S dt ⃛q, so the bias grows with S = Σ_j K_ij).
double tracking_tolerance(double S) { return 1e-4 * (1.0 + 0.5 * S); }

class SwarmConvergence : public ::testing::TestWithParam<std::tuple<PlantCase, GraphCase>> {};

TEST_P(SwarmConvergence, SyncAndTrackingErrorsConverge) {
  // Arrange
  const auto& [plant, graph] = GetParam();
  const int n = plant.make().dof();
  SwarmSetup setup{plant, graph.make(n), graph.source};
  setup.duration = 5.0;
  double S = 0.0;  // the largest Σ_j K_ij of the graph
  for (int i = 0; i < setup.graph.robots(); ++i) {
    double sum = 0.0;
    for (int j : setup.graph.peers_of(i)) sum += (*setup.graph.gain(i, j))[0];
    S = std::max(S, sum);
  }
  setup.tolerance = tracking_tolerance(S);
  // Act
  const SwarmResult r = simulate_swarm(setup);
  // Assert
  ASSERT_FALSE(r.diverged);
  EXPECT_LT(r.late_sync, 1e-4);
  EXPECT_LT(r.late_tracking, tracking_tolerance(S));
  EXPECT_LT(r.settle_time, 4.5);
  RecordProperty("settle_time_s", std::to_string(r.settle_time));
  RecordProperty("final_sync", std::to_string(r.final_sync));
  RecordProperty("final_tracking", std::to_string(r.final_tracking));
  std::printf("[ figures  ] %s/%s: settle %.3f s, final sync %.2e, final tracking %.2e\n", plant.name.c_str(),
              graph.name.c_str(), r.settle_time, r.final_sync, r.final_tracking);
}

std::vector<GraphCase> graph_cases() {
  using AS = AccelerationSource;
  auto all3 = [](double k) { return [k](int n) { return CouplingGraph::all_to_all(3, Vector::Constant(n, k)); }; };
  auto ring4 = [](double k) { return [k](int n) { return CouplingGraph::ring(4, Vector::Constant(n, k)); }; };
  auto star4 = [](double k) { return [k](int n) { return CouplingGraph::star(4, 0, Vector::Constant(n, k)); }; };
  // k = 0.15: λ_max(L) ≤ 0.6 < 0.82 (the Previous limit at δ = 0.2) on these graphs, so Previous
  // is stable too. k = 0.75 (S up to 2.25): Implicit only.
  return {
      {"AllToAll3Weak_Implicit", all3(0.15), AS::Implicit},  {"AllToAll3Weak_Previous", all3(0.15), AS::Previous},
      {"Ring4Weak_Implicit", ring4(0.15), AS::Implicit},     {"Ring4Weak_Previous", ring4(0.15), AS::Previous},
      {"Star4Weak_Implicit", star4(0.15), AS::Implicit},     {"Star4Weak_Previous", star4(0.15), AS::Previous},
      {"AllToAll3Strong_Implicit", all3(0.75), AS::Implicit}, {"Ring4Strong_Implicit", ring4(0.75), AS::Implicit},
      {"Star4Strong_Implicit", star4(0.75), AS::Implicit},
  };
}

std::string swarm_case_name(const ::testing::TestParamInfo<std::tuple<PlantCase, GraphCase>>& param_info) {
  return std::get<0>(param_info.param).name + "_" + std::get<1>(param_info.param).name;
}

INSTANTIATE_TEST_SUITE_P(PlantsAndGraphs, SwarmConvergence,
                         ::testing::Combine(::testing::ValuesIn(plant_cases()), ::testing::ValuesIn(graph_cases())),
                         swarm_case_name);

TEST(SwarmDropout, APeerThatDropsOutLeavesTheOthersSynchronized) {
  // Robot 2 of a ring of 4 goes silent after 1 s (its neighbours drop it from the sum); the
  // swarm, now a line 3-0-1 plus a robot tracking q_d alone, still converges.
  SwarmSetup setup{plant_cases()[0], CouplingGraph::ring(4, Vector::Constant(2, 0.5)), AccelerationSource::Implicit};
  setup.peer_present = [](int i, int j, double t) { return t < 1.0 || (i != 2 && j != 2); };
  const SwarmResult r = simulate_swarm(setup);
  ASSERT_FALSE(r.diverged);
  EXPECT_LT(r.late_sync, 1e-4);
  EXPECT_LT(r.late_tracking, 1e-4);
}

// ---------------------------------------------------------------------------------------------
// (3) The stability of the Previous mode.

/// One robot coupled to a virtual peer that is exactly on q_d (so the peer's q̈ is exact and only
/// the robot's own one-step-old q̈ is in the loop): the recursion is q̈[k] = −S q̈[k−1] + ….
SwarmResult single_robot_with_exact_peer(const PlantCase& plant, double S, AccelerationSource source,
                                         double delta = -1.0, double duration = 5.0) {
  if (delta < 0.0) delta = plant.delta;
  const PlanarArm arm = plant.make();
  const int n = arm.dof();
  const SinusoidTrajectory desired = desired_for(n);
  TrajectorySample d = desired.make_sample();
  desired.evaluate(0.0, d);
  const Gains g = gains_for(arm, d.pos, delta);
  PdPlusController sut(arm.clone(), g.kp, g.kd, source);
  plants::PlantSimulator sim(arm.clone(), plants::JointState{d.pos + Vector::Constant(n, 0.2), Vector::Zero(n)});
  CoupledReferenceBuilder builder(n, {Vector::Constant(n, S)}, MissingPeerPolicy::Drop);
  CoupledReference ref(n);
  Vector u(n), qdd(n), qdd_prev = Vector::Zero(n);
  SwarmResult r;
  const double dt = kDt;
  const long steps = std::lround(duration / dt);
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    desired.evaluate(t, d);
    const Vector q = sim.state().q, qd = sim.state().qd;
    r.final_tracking = (q - d.pos).norm();
    const PeerInput peer{&d.pos, &d.vel, &d.acc, 1.0};
    builder.compute(d.pos, d.vel, d.acc, q, qd, std::span<const PeerInput>(&peer, 1), ref);
    if (sut.update(ControlInput{t, &q, &qd, &sim.acceleration(), &ref}, u, qdd) != ControlStatus::Ok ||
        !std::isfinite(r.final_tracking)) {
      r.diverged = true;
      break;
    }
    record_accel(r, t, duration, sim.acceleration(), qdd_prev);
    if (r.max_accel > 1e7) {
      r.diverged = true;
      break;
    }
    sim.advance(u, dt);
  }
  return r;
}

class PreviousModeStability : public ::testing::TestWithParam<PlantCase> {};

TEST_P(PreviousModeStability, OwnAccelerationRecursionNeedsSBelowOneInTheFastSamplingLimit) {
  // δ = 0.005: the limit (2 − δ)/(2 + δ) = 0.9975, i.e. the header's "every S_ii < 1".
  for (double S : {0.5, 0.95}) {
    const SwarmResult r = single_robot_with_exact_peer(GetParam(), S, AccelerationSource::Previous, 0.005, 4.0);
    EXPECT_FALSE(r.growing()) << "S = " << S << ", late |Δq̈| = " << r.late_alt;
  }
  for (double S : {1.02, 1.1, 2.0}) {
    const SwarmResult previous = single_robot_with_exact_peer(GetParam(), S, AccelerationSource::Previous, 0.005, 4.0);
    EXPECT_TRUE(previous.growing()) << "S = " << S << ", late |Δq̈| = " << previous.late_alt;
  }
}

/// Bisection on S for the Previous mode: the smallest S whose acceleration recursion grows.
double measured_previous_limit(const PlantCase& plant, double delta) {
  double lo = 0.2, hi = 1.5;
  while (hi - lo > 1e-3) {
    const double mid = 0.5 * (lo + hi);
    (single_robot_with_exact_peer(plant, mid, AccelerationSource::Previous, delta).growing() ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

PlanarArm make_one_link_horizontal() { return PlanarArm({PlanarLink::uniform_rod(0.5, 2.0)}, plants::Plane::Horizontal); }

TEST(PreviousModeLimit, IsTwoMinusDeltaOverTwoPlusDeltaOnALinearPlant) {
  // A 1-DOF frictionless horizontal link is linear and time invariant: the sampled recursion's
  // limit S* = (2 − δ)/(2 + δ) (docs/control.md) must then be met to the bisection resolution.
  const PlantCase plant{"OneLinkHorizontal", make_one_link_horizontal, 0.2};
  for (double delta : {0.005, 0.05, 0.2, 0.4, 0.8}) {
    const double measured = measured_previous_limit(plant, delta);
    EXPECT_NEAR(measured, predicted_previous_limit(delta), 2e-3) << "delta = " << delta;
  }
}

TEST_P(PreviousModeStability, SampledLimitIsAtLeastTheLinearOneAndImplicitHasNone) {
  // Arrange
  const PlanarArm arm = GetParam().make();
  TrajectorySample d = desired_for(arm.dof()).make_sample();
  desired_for(arm.dof()).evaluate(0.0, d);
  const double delta = gains_for(arm, d.pos, GetParam().delta).delta;
  const double limit = predicted_previous_limit(delta);
  // Act
  const double measured = measured_previous_limit(GetParam(), GetParam().delta);
  RecordProperty("previous_limit_measured", std::to_string(measured));
  std::printf("[ figures  ] %s: Previous-mode limit on S at delta = %.3f: measured %.4f, linear prediction %.4f\n",
              GetParam().name.c_str(), delta, measured, limit);
  // Assert: the linear prediction is a safe bound on these plants (friction inside the measured q̈
  // and a configuration-dependent M only move the limit up), never beyond S = 1; below it
  // Previous tracks, above 1 it grows, while Implicit with the same gains converges for every S.
  EXPECT_GE(measured, limit - 5e-3);
  EXPECT_LT(measured, 1.0);
  EXPECT_LT(single_robot_with_exact_peer(GetParam(), 0.8 * limit, AccelerationSource::Previous).final_tracking, 1e-4);
  for (double S : {1.0, 1.5, 4.0}) {
    EXPECT_TRUE(single_robot_with_exact_peer(GetParam(), S, AccelerationSource::Previous).growing()) << S;
    const SwarmResult implicit = single_robot_with_exact_peer(GetParam(), S, AccelerationSource::Implicit);
    EXPECT_FALSE(implicit.growing()) << "S = " << S;
    EXPECT_LT(implicit.final_tracking, 1e-4) << "S = " << S;
  }
}

TEST_P(PreviousModeStability, InASwarmTheLaplacianSpectralRadiusMustBeBelowTheLimit) {
  // With the peers' q̈ one step old too, the recursion is q̈[k] = −L q̈[k−1] + … (L the weighted
  // Laplacian of each joint), so the limit applies to λ_max(L), not to S = Σ_j K_ij. All-to-all
  // of 3 with gain k: S = 2k, λ_max(L) = 3k.
  const int n = GetParam().make().dof();
  const double limit = measured_previous_limit(GetParam(), GetParam().delta);
  auto run = [&](double k, AccelerationSource source) {
    SwarmSetup setup{GetParam(), CouplingGraph::all_to_all(3, Vector::Constant(n, k)), source};
    return simulate_swarm(setup);
  };
  const double linear = predicted_previous_limit(GetParam().delta);
  const SwarmResult stable = run(0.9 * std::min(limit, linear) / 3.0, AccelerationSource::Previous);
  EXPECT_FALSE(stable.growing());
  EXPECT_LT(stable.late_sync, 1e-4);
  EXPECT_LT(stable.late_tracking, 1e-4);
  // λ_max(L) = 1.2 S* but S = 0.8 S* < S*: S below the single-robot limit is not enough.
  EXPECT_TRUE(run(1.2 * std::max(limit, linear) / 3.0, AccelerationSource::Previous).growing());
  EXPECT_TRUE(run(0.6, AccelerationSource::Previous).growing());                 // S = 1.2
  const SwarmResult implicit = run(0.6, AccelerationSource::Implicit);
  EXPECT_FALSE(implicit.growing());
  EXPECT_LT(implicit.late_sync, 1e-4);
  EXPECT_LT(implicit.late_tracking, tracking_tolerance(1.2));
}

INSTANTIATE_TEST_SUITE_P(Plants, PreviousModeStability, ::testing::ValuesIn(plant_cases()),
                         plant_case_name);

}  // namespace
}  // namespace robosync::control
