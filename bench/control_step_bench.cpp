// One control step (PD+ update + one RK4 step of the plant, four dynamics evaluations) with the
// generic n-link PlanarArm, next to hand-written closed forms doing the same arithmetic with
// fixed-size Eigen (2 links, with and without gravity; seed C's 3-link arm); the generic step for
// 3, 6 and 7 links; and the bare model kernels for n = 2, 3, 6, 7 (docs/compute.md).
//
//   robosync_bench_step --benchmark_min_time=0.2 --benchmark_repetitions=7 --benchmark_report_aggregates_only=true
//
// The reference is an uncoupled sinusoid (no peers: q_r = q_d), the control period and the RK4
// step are 1 ms, the controller's model is an exact copy of the plant's.

#include <benchmark/benchmark.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "robosync/control/pd_plus.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/plants/simulator.hpp"

namespace {

using robosync::plants::DynamicsWorkspace;
using robosync::plants::Matrix;
using robosync::plants::Plane;
using robosync::plants::PlanarArm;
using robosync::plants::PlanarLink;
using robosync::plants::Vector;

constexpr double kDt = 1e-3;
constexpr double kOmega = 2.0;  // rad/s of the desired sinusoid
constexpr double kAmplitude = 0.5;

/// Desired q_d(t) = A sin(ω t + j), and its derivatives, joint j.
template <class V>
void desired(double t, V& q, V& qd, V& qdd) {
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    const double phase = kOmega * t + static_cast<double>(j);
    const double s = std::sin(phase);
    const double c = std::cos(phase);
    q[j] = kAmplitude * s;
    qd[j] = kAmplitude * kOmega * c;
    qdd[j] = -kAmplitude * kOmega * kOmega * s;
  }
}

PlanarArm two_link_vertical() {
  // The SCARA's links standing in a vertical plane: exercises the gravity terms too.
  const PlanarArm scara = robosync::plants::make_seed_b_scara();
  return PlanarArm(scara.links(), Plane::Vertical, 9.81);
}

PlanarArm n_link_vertical(int n) {
  std::vector<PlanarLink> links;
  for (int i = 0; i < n; ++i) {
    PlanarLink l = PlanarLink::uniform_rod(0.4 - 0.04 * i, 3.0 - 0.4 * i);
    l.friction = 0.5;
    l.armature = 1e-3;
    links.push_back(l);
  }
  return PlanarArm(std::move(links), Plane::Vertical, 9.81);
}

/// PD gains that suit the arm at the 1 ms period: per joint, ω² m_j and 2ζω m_j at q = q_d(0)
/// (ω = 20 rad/s, ζ = 1) with m_j = 1 / (M⁻¹)_jj, the inertia joint j sees with the others free,
/// so that no light distal link is driven past the sampled loop's stability limit (M_jj would:
/// it drives a 6-link chain unstable). Both implementations use the same gains.
void gains_for(const PlanarArm& arm, Vector& kp, Vector& kd) {
  const int n = arm.dof();
  Vector q(n), qd(n), qdd(n);
  desired(0.0, q, qd, qdd);
  Matrix M(n, n);
  arm.mass_matrix(q, M);
  const Vector m = M.inverse().diagonal().cwiseInverse();
  constexpr double omega = 20.0;
  kp = omega * omega * m;
  kd = 2.0 * omega * m;
}

// ---------------------------------------------------------------------------------------------
// Generic: PdPlusController + PlantSimulator on a PlanarArm.

/// One robot's loop: PD+ update on the (uncoupled) reference, then one simulator advance.
class GenericLoop {
 public:
  explicit GenericLoop(const PlanarArm& arm)
      : n_(arm.dof()), controller_(make_controller(arm)), ref_(n_), u_(n_), qdd_expected_(n_),
        sim_(arm.clone(), initial(n_)) {}

  void step() noexcept {
    desired(t_, ref_.q, ref_.qd, ref_.qdd_base);
    robosync::control::ControlInput in;
    in.t = t_;
    in.q = &sim_.state().q;
    in.qd = &sim_.state().qd;
    in.qdd_measured = &sim_.acceleration();
    in.reference = &ref_;
    benchmark::DoNotOptimize(controller_.update(in, u_, qdd_expected_));
    sim_.advance(u_, kDt);
    t_ += kDt;
  }
  [[nodiscard]] const Vector& q() const noexcept { return sim_.state().q; }
  [[nodiscard]] double tracking_error() const { return (sim_.state().q - ref_.q).norm(); }

 private:
  static robosync::control::PdPlusController make_controller(const PlanarArm& arm) {
    Vector kp;
    Vector kd;
    gains_for(arm, kp, kd);
    return robosync::control::PdPlusController(arm.clone(), kp, kd);
  }
  static robosync::plants::JointState initial(int n) {
    robosync::plants::JointState s{Vector(n), Vector(n)};
    Vector qdd(n);
    desired(0.0, s.q, s.qd, qdd);
    return s;
  }

  int n_;
  robosync::control::PdPlusController controller_;
  robosync::control::CoupledReference ref_;
  Vector u_;
  Vector qdd_expected_;
  robosync::plants::PlantSimulator sim_;
  double t_ = 0.0;
};

void run_generic_step(benchmark::State& state, const PlanarArm& arm) {
  GenericLoop loop(arm);
  for (auto _ : state) {
    loop.step();
    benchmark::DoNotOptimize(loop.q().data());
  }
  state.counters["tracking_error"] = loop.tracking_error();
}

void BM_ControlStep_Generic_2Link_Horizontal(benchmark::State& state) {
  run_generic_step(state, robosync::plants::make_seed_b_scara());
}
void BM_ControlStep_Generic_2Link_Vertical(benchmark::State& state) { run_generic_step(state, two_link_vertical()); }
void BM_ControlStep_Generic_3Link_Horizontal(benchmark::State& state) {
  run_generic_step(state, robosync::plants::make_seed_c_redundant_arm());
}

// ---------------------------------------------------------------------------------------------
// Closed-form baselines. 2 links: seed B eq. (1) with armature, friction and gain, fixed-size Eigen,
// the same PD+ law (implicit acceleration, no coupling) and RK4 inline.

struct TwoLinkParams {
  double m1, m2, l1, lc1, lc2, I1, I2, Jm1, Jm2, g0;
  Eigen::Vector2d B, K;

  static TwoLinkParams from(const PlanarArm& arm) {
    const auto& L = arm.links();
    TwoLinkParams p{};
    p.m1 = L[0].mass;
    p.m2 = L[1].mass;
    p.l1 = L[0].length;
    p.lc1 = L[0].com;
    p.lc2 = L[1].com;
    p.I1 = L[0].inertia;
    p.I2 = L[1].inertia;
    p.Jm1 = L[0].armature;
    p.Jm2 = L[1].armature;
    p.g0 = arm.plane() == Plane::Vertical ? 9.81 : 0.0;
    p.B << L[0].friction, L[1].friction;
    p.K << L[0].input_gain, L[1].input_gain;
    return p;
  }
};

template <bool Gravity>
struct ClosedFormTwoLink {
  static constexpr int N = 2;
  using Vec = Eigen::Vector2d;
  using Mat = Eigen::Matrix2d;
  static ClosedFormTwoLink from(const PlanarArm& arm) { return {TwoLinkParams::from(arm)}; }
  TwoLinkParams p;

  void terms(const Eigen::Vector2d& q, const Eigen::Vector2d& qd, Eigen::Matrix2d& M, Eigen::Matrix2d& C,
             Eigen::Vector2d& g) const {
    const double c2 = std::cos(q[1]);
    const double s2 = std::sin(q[1]);
    const double a = p.m2 * p.l1 * p.lc2;
    const double H22 = p.m2 * p.lc2 * p.lc2 + p.I2;
    const double H12 = a * c2 + H22;
    const double H11 = p.m1 * p.lc1 * p.lc1 + p.I1 + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2 + 2.0 * p.l1 * p.lc2 * c2) + p.I2;
    M << H11 + p.Jm1, H12, H12, H22 + p.Jm2;
    const double h = a * s2;
    C << -h * qd[1], -h * (qd[0] + qd[1]), h * qd[0], 0.0;
    if constexpr (Gravity) {
      const double c1 = std::cos(q[0]);
      const double c12 = std::cos(q[0] + q[1]);
      g << p.g0 * ((p.m1 * p.lc1 + p.m2 * p.l1) * c1 + p.m2 * p.lc2 * c12), p.g0 * p.m2 * p.lc2 * c12;
    } else {
      g.setZero();
    }
  }

  static Eigen::Vector2d solve(const Eigen::Matrix2d& M, const Eigen::Vector2d& b) {
    const double det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
    return Eigen::Vector2d(M(1, 1) * b[0] - M(0, 1) * b[1], M(0, 0) * b[1] - M(1, 0) * b[0]) / det;
  }

  Eigen::Vector2d forward(const Eigen::Vector2d& q, const Eigen::Vector2d& qd, const Eigen::Vector2d& u) const {
    Eigen::Matrix2d M;
    Eigen::Matrix2d C;
    Eigen::Vector2d g;
    terms(q, qd, M, C, g);
    return solve(M, p.K.cwiseProduct(u) - C * qd - g - p.B.cwiseProduct(qd));
  }
};

// Closed-form 3-link horizontal baseline (the redundant arm of seed C): M(q) written out in
// c2, c3, c23 (angle addition: two sincos), ∂M/∂q likewise, C from the Christoffel symbols of
// those, M⁻¹ by cofactors; fixed-size Eigen.
struct ClosedFormThreeLink {
  static constexpr int N = 3;
  using Vec = Eigen::Vector3d;
  using Mat = Eigen::Matrix3d;
  struct Params {
    double d1, d2, d3, b12, b13, b23;  // M's constant parts and the cos coefficients
    Eigen::Vector3d Jm, B, K;
  } p;

  static ClosedFormThreeLink from(const PlanarArm& arm) {
    const auto& L = arm.links();
    ClosedFormThreeLink m{};
    const double m1 = L[0].mass, m2 = L[1].mass, m3 = L[2].mass;
    const double l1 = L[0].length, l2 = L[1].length;
    const double lc1 = L[0].com, lc2 = L[1].com, lc3 = L[2].com;
    m.p.d1 = L[0].inertia + m1 * lc1 * lc1 + (m2 + m3) * l1 * l1;
    m.p.d2 = L[1].inertia + m2 * lc2 * lc2 + m3 * l2 * l2;
    m.p.d3 = L[2].inertia + m3 * lc3 * lc3;
    m.p.b12 = l1 * (m2 * lc2 + m3 * l2);
    m.p.b13 = m3 * l1 * lc3;
    m.p.b23 = m3 * l2 * lc3;
    for (int j = 0; j < 3; ++j) {
      m.p.Jm[j] = L[static_cast<std::size_t>(j)].armature;
      m.p.B[j] = L[static_cast<std::size_t>(j)].friction;
      m.p.K[j] = L[static_cast<std::size_t>(j)].input_gain;
    }
    return m;
  }

  void terms(const Vec& q, const Vec& qd, Mat& M, Mat& C, Vec& g) const {
    const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
    const double c3 = std::cos(q[2]), s3 = std::sin(q[2]);
    const double c23 = c2 * c3 - s2 * s3, s23 = s2 * c3 + c2 * s3;
    const double e3 = p.b23 * c3, e2 = p.b12 * c2, e23 = p.b13 * c23;
    M(2, 2) = p.d3;
    M(1, 2) = M(2, 1) = p.d3 + e3;
    M(1, 1) = p.d2 + p.d3 + 2.0 * e3;
    M(0, 2) = M(2, 0) = p.d3 + e3 + e23;
    M(0, 1) = M(1, 0) = p.d2 + p.d3 + 2.0 * e3 + e2 + e23;
    M(0, 0) = p.d1 + p.d2 + p.d3 + 2.0 * (e3 + e2 + e23);
    M.diagonal() += p.Jm;
    // D[i] = ∂M/∂q_i (∂M/∂q_1 = 0).
    const double f2 = p.b12 * s2, f3 = p.b23 * s3, f23 = p.b13 * s23;
    Mat D[3];
    D[0].setZero();
    D[1] << -2.0 * (f2 + f23), -(f2 + f23), -f23, -(f2 + f23), 0.0, 0.0, -f23, 0.0, 0.0;
    D[2] << -2.0 * (f3 + f23), -(2.0 * f3 + f23), -(f3 + f23), -(2.0 * f3 + f23), -2.0 * f3, -f3, -(f3 + f23), -f3, 0.0;
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) {
        double c = 0.0;
        for (int i = 0; i < 3; ++i) c += 0.5 * (D[i](k, j) + D[j](k, i) - D[k](i, j)) * qd[i];
        C(k, j) = c;
      }
    }
    g.setZero();
  }

  static Vec solve(const Mat& M, const Vec& b) { return M.inverse() * b; }  // cofactors, fixed size

  Vec forward(const Vec& q, const Vec& qd, const Vec& u) const {
    Mat M;
    Mat C;
    Vec g;
    terms(q, qd, M, C, g);
    return solve(M, p.K.cwiseProduct(u) - C * qd - g - p.B.cwiseProduct(qd));
  }
};

template <class Model>
class ClosedFormLoop {
  using V = typename Model::Vec;
  using Mx = typename Model::Mat;

 public:
  explicit ClosedFormLoop(const PlanarArm& arm) : model_(Model::from(arm)) {
    Vector kp_n;
    Vector kd_n;
    gains_for(arm, kp_n, kd_n);
    kp_ = kp_n;
    kd_ = kd_n;
    desired(0.0, qr_, qdr_, qddr_);
    q_ = qr_;
    qd_ = qdr_;
  }

  void step() noexcept {
    desired(t_, qr_, qdr_, qddr_);
    // PD+ (implicit acceleration with S = 0: q̈ = q̈_d + M⁻¹(−(C + B + K_d) ṡ − K_p s), which
    // the controller publishes; without coupling q̈_r = q̈_d).
    Mx M;
    Mx C;
    V g;
    model_.terms(q_, qd_, M, C, g);
    const V s = q_ - qr_;
    const V sd = qd_ - qdr_;
    const V qdd_expected =
        qddr_ + model_.solve(M, -(C * sd) - (model_.p.B + kd_).cwiseProduct(sd) - kp_.cwiseProduct(s));
    benchmark::DoNotOptimize(qdd_expected.data());
    const V tau =
        M * qddr_ + C * qdr_ + g + model_.p.B.cwiseProduct(qdr_) - kd_.cwiseProduct(sd) - kp_.cwiseProduct(s);
    const V u = tau.cwiseQuotient(model_.p.K);
    // RK4.
    const V k1q = qd_;
    const V k1v = model_.forward(q_, qd_, u);
    const V k2q = qd_ + 0.5 * kDt * k1v;
    const V k2v = model_.forward(q_ + 0.5 * kDt * k1q, k2q, u);
    const V k3q = qd_ + 0.5 * kDt * k2v;
    const V k3v = model_.forward(q_ + 0.5 * kDt * k2q, k3q, u);
    const V k4q = qd_ + kDt * k3v;
    const V k4v = model_.forward(q_ + kDt * k3q, k4q, u);
    q_ += (kDt / 6.0) * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
    qd_ += (kDt / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    // The simulator's acceleration at the new state (PlantSimulator::acceleration()).
    const V qdd = model_.forward(q_, qd_, u);
    benchmark::DoNotOptimize(qdd.data());
    t_ += kDt;
  }
  [[nodiscard]] const V& q() const noexcept { return q_; }
  [[nodiscard]] double tracking_error() const { return (q_ - qr_).norm(); }

 private:
  Model model_;
  V kp_, kd_, qr_, qdr_, qddr_, q_, qd_;
  double t_ = 0.0;
};

template <class Model>
void run_closed_form_step(benchmark::State& state, const PlanarArm& arm) {
  {
    // Not timed: the baseline must compute what the generic path computes (same trajectory).
    GenericLoop generic(arm);
    ClosedFormLoop<Model> closed(arm);
    double diff = 0.0;
    for (int k = 0; k < 2000; ++k) {
      generic.step();
      closed.step();
      diff = std::max(diff, (generic.q() - closed.q()).cwiseAbs().maxCoeff());
    }
    state.counters["max_q_diff_vs_generic"] = diff;
    if (!(diff < 1e-9)) state.SkipWithError("closed-form baseline disagrees with the generic arm");
  }
  ClosedFormLoop<Model> loop(arm);
  for (auto _ : state) {
    loop.step();
    benchmark::DoNotOptimize(loop.q().data());
  }
  state.counters["tracking_error"] = loop.tracking_error();
}

void BM_ControlStep_ClosedForm_2Link_Horizontal(benchmark::State& state) {
  run_closed_form_step<ClosedFormTwoLink<false>>(state, robosync::plants::make_seed_b_scara());
}
void BM_ControlStep_ClosedForm_2Link_Vertical(benchmark::State& state) {
  run_closed_form_step<ClosedFormTwoLink<true>>(state, two_link_vertical());
}
void BM_ControlStep_ClosedForm_3Link_Horizontal(benchmark::State& state) {
  run_closed_form_step<ClosedFormThreeLink>(state, robosync::plants::make_seed_c_redundant_arm());
}

BENCHMARK(BM_ControlStep_Generic_2Link_Horizontal);
BENCHMARK(BM_ControlStep_ClosedForm_2Link_Horizontal);
BENCHMARK(BM_ControlStep_Generic_2Link_Vertical);
BENCHMARK(BM_ControlStep_ClosedForm_2Link_Vertical);
BENCHMARK(BM_ControlStep_Generic_3Link_Horizontal);
BENCHMARK(BM_ControlStep_ClosedForm_3Link_Horizontal);

// Beyond three links the kernels keep their dynamic size (n_link_vertical's rods).
void BM_ControlStep_Generic_NLink_Vertical(benchmark::State& state) {
  run_generic_step(state, n_link_vertical(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_ControlStep_Generic_NLink_Vertical)->Arg(3)->Arg(6)->Arg(7);

// ---------------------------------------------------------------------------------------------
// Bare kernels of the generic arm (vertical, n uniform-ish rods).

struct KernelFixture {
  explicit KernelFixture(int n)
      : arm(n_link_vertical(n)), q(Vector::LinSpaced(n, 0.3, 1.1)), qd(Vector::LinSpaced(n, -1.0, 1.5)),
        u(Vector::Constant(n, 0.5)), M(n, n), C(n, n), qdd(n), ws(n) {}
  /// A different q every iteration, so PlanarArm's cache of the link angles never hides the
  /// trigonometry (alternates between two poses; a dynamics evaluation still shares it).
  void next_q() noexcept { q[0] = -q[0]; }
  PlanarArm arm;
  Vector q, qd, u;
  Matrix M, C;
  Vector qdd;
  DynamicsWorkspace ws;
};

void BM_MassMatrix(benchmark::State& state) {
  KernelFixture f(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    f.next_q();
    f.arm.mass_matrix(f.q, f.M);
    benchmark::DoNotOptimize(f.M.data());
    benchmark::ClobberMemory();
  }
}

void BM_CoriolisMatrix(benchmark::State& state) {
  KernelFixture f(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    f.next_q();
    f.arm.coriolis_matrix(f.q, f.qd, f.C);
    benchmark::DoNotOptimize(f.C.data());
    benchmark::ClobberMemory();
  }
}

void BM_ForwardDynamics(benchmark::State& state) {
  KernelFixture f(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    f.next_q();
    robosync::plants::forward_dynamics(f.arm, f.q, f.qd, f.u, f.qdd, f.ws);
    benchmark::DoNotOptimize(f.qdd.data());
    benchmark::ClobberMemory();
  }
}

void BM_ForwardDynamics_ClosedForm2Link(benchmark::State& state) {
  const ClosedFormTwoLink<true> model{TwoLinkParams::from(n_link_vertical(2))};
  const Eigen::Vector2d q(0.3, 1.1);  // the fixture's poses
  const Eigen::Vector2d qd(-1.0, 1.5);
  const Eigen::Vector2d u(0.5, 0.5);
  Eigen::Vector2d q_var = q;
  for (auto _ : state) {
    q_var[0] = -q_var[0];
    Eigen::Vector2d qdd = model.forward(q_var, qd, u);
    benchmark::DoNotOptimize(qdd.data());
    benchmark::ClobberMemory();
  }
}

BENCHMARK(BM_MassMatrix)->Arg(2)->Arg(3)->Arg(6)->Arg(7);
BENCHMARK(BM_CoriolisMatrix)->Arg(2)->Arg(3)->Arg(6)->Arg(7);
BENCHMARK(BM_ForwardDynamics)->Arg(2)->Arg(3)->Arg(6)->Arg(7);
BENCHMARK(BM_ForwardDynamics_ClosedForm2Link);

}  // namespace

BENCHMARK_MAIN();
