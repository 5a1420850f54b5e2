// Generic n-link planar arm with revolute joints.
//
// Derivation (used by every kernel below). With absolute link angles φ = L q (L lower-triangular
// ones, φ_s = q_1 + … + q_s) the centre of mass of link i is
//
//   p_i = Σ_{s≤i} r_is u(φ_s),   r_is = l_s (s < i), lc_i (s = i),   u(φ) = (cos φ, sin φ),
//
// so its velocity is ṗ_i = Σ_{s≤i} r_is R(φ_s) φ̇_s with R(φ) = (−sin φ, cos φ) and
//
//   T = ½ Σ_{s,t} [A_st cos(φ_s − φ_t) + δ_st I_s] φ̇_s φ̇_t + ½ Σ_j J_m,j q̇_j²,
//   A_st = Σ_{i ≥ max(s,t)} m_i r_is r_it.
//
// In absolute coordinates the inertia matrix is M̃(φ) = A∘cos(φ_s − φ_t) + diag(I); because
// φ = L q is linear, M(q) = Lᵀ M̃ L + diag(J_m), i.e. M_jk = Σ_{s≥j} Σ_{t≥k} M̃_st + J_m,j δ_jk
// (the sum over i ≥ max(j, k) in the textbook formula is folded into A). The Christoffel symbols
// of the first kind transform as a tensor under a linear change of coordinates, so the
// Christoffel C of the joint coordinates is C = Lᵀ C̃ L, with C̃ the Christoffel matrix of M̃:
// from ∂M̃_st/∂φ_u = −A_st sin(φ_s − φ_t)(δ_us − δ_ut),
//
//   C̃_st = Σ_u ½(∂M̃_st/∂φ_u + ∂M̃_su/∂φ_t − ∂M̃_ut/∂φ_s) φ̇_u = A_st sin(φ_s − φ_t) φ̇_t,
//
// (zero on the diagonal). This is exactly C_kj = Σ_i Γ_ijk q̇_i of RigidBodyModel, computed in
// O(n²) instead of O(n³) (the tests check it against Christoffel symbols of a finite-difference
// ∂M/∂q). Gravity: U = g0 Σ_i m_i p_i,y = g0 Σ_s a_s sin φ_s with a_s = m_s lc_s + l_s Σ_{i>s} m_i,
// so g_j = ∂U/∂q_j = g0 Σ_{s≥j} a_s cos φ_s.
//
// Every Lᵀ X L product is two in-place suffix-sum passes over a preallocated matrix. Up to three
// links the kernels run at a compile-time size (PlanarArm::Kernels), the same code as the dynamic
// size, and forward dynamics fuses M, C, g and the solve: the dynamic path's result to the bit.

#include "robosync/plants/planar_arm.hpp"

#include "small_spd.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace robosync::plants {

namespace {

[[noreturn]] void throw_bad_link(std::size_t index, const char* parameter, double value, const char* range) {
  std::ostringstream os;
  os << "PlanarArm: link " << index + 1 << ": " << parameter << " = " << value << " is invalid (must be "
     << range << ")";
  throw std::invalid_argument(os.str());
}

void validate(const std::vector<PlanarLink>& links, double gravity) {
  if (links.empty()) {
    throw std::invalid_argument("PlanarArm: needs at least one link (got 0)");
  }
  if (!std::isfinite(gravity) || gravity < 0.0) {
    std::ostringstream os;
    os << "PlanarArm: gravity_acceleration = " << gravity << " is invalid (must be finite and >= 0)";
    throw std::invalid_argument(os.str());
  }
  for (std::size_t i = 0; i < links.size(); ++i) {
    const PlanarLink& k = links[i];
    if (!std::isfinite(k.length) || !(k.length > 0.0)) throw_bad_link(i, "length", k.length, "finite and > 0");
    if (!std::isfinite(k.mass) || !(k.mass > 0.0)) throw_bad_link(i, "mass", k.mass, "finite and > 0");
    if (!std::isfinite(k.com) || k.com < 0.0 || k.com > k.length) {
      throw_bad_link(i, "com", k.com, ("in [0, length = " + std::to_string(k.length) + "]").c_str());
    }
    if (!std::isfinite(k.inertia) || k.inertia < 0.0) throw_bad_link(i, "inertia", k.inertia, "finite and >= 0");
    if (!std::isfinite(k.friction) || k.friction < 0.0) {
      throw_bad_link(i, "friction", k.friction, "finite and >= 0");
    }
    if (!std::isfinite(k.armature) || k.armature < 0.0) {
      throw_bad_link(i, "armature", k.armature, "finite and >= 0");
    }
    if (!std::isfinite(k.input_gain) || k.input_gain == 0.0) {
      throw_bad_link(i, "input_gain", k.input_gain, "finite and != 0");
    }
  }
}

/// X ← Lᵀ X L in place for L lower-triangular ones: X_jk ← Σ_{s≥j} Σ_{t≥k} X_st. X is column-major
/// n×n; N > 0 fixes n at compile time (the loops unroll), N = 0 takes n. Every kernel below is
/// written once for both, so the fixed-size path gives the dynamic path's bits.
template <int N>
[[gnu::always_inline]] inline void suffix_sum_both(double* X, int n_runtime) noexcept {
  const int n = N > 0 ? N : n_runtime;
  ROBOSYNC_UNROLL
  for (int k = 0; k < n; ++k) {
    ROBOSYNC_UNROLL
    for (int j = n - 2; j >= 0; --j) X[j + k * n] += X[j + 1 + k * n];
  }
  ROBOSYNC_UNROLL
  for (int k = n - 2; k >= 0; --k) {
    ROBOSYNC_UNROLL
    for (int j = 0; j < n; ++j) X[j + k * n] += X[j + (k + 1) * n];
  }
}

}  // namespace

/// The kernels, each once for a compile-time size and the dynamic one; a nested struct so that they
/// read the arm's constants and angle scratch directly.
struct PlanarArm::Kernels {
  template <int N>
  [[gnu::always_inline]] static void angles(const PlanarArm& a, const double* q, int n_runtime) noexcept {
    const int n = N > 0 ? N : n_runtime;
    double phi = 0.0;
    ROBOSYNC_UNROLL
    for (int s = 0; s < n; ++s) {
      phi += q[s];
      a.cos_phi_[s] = std::cos(phi);
      a.sin_phi_[s] = std::sin(phi);
    }
  }

  template <int N>
  [[gnu::always_inline]] static void mass_matrix(const PlanarArm& a, double* M, int n_runtime) noexcept {
    const int n = N > 0 ? N : n_runtime;
    const double* c = a.cos_phi_.data();
    const double* sn = a.sin_phi_.data();
    ROBOSYNC_UNROLL
    for (int t = 0; t < n; ++t) {
      ROBOSYNC_UNROLL
      for (int s = t + 1; s < n; ++s) {
        // cos(φ_s − φ_t)
        M[s + t * n] = a.coupling_(s, t) * (c[s] * c[t] + sn[s] * sn[t]);
        M[t + s * n] = M[s + t * n];
      }
      M[t + t * n] = a.coupling_(t, t) + a.inertia_[t];
    }
    suffix_sum_both<N>(M, n);
    ROBOSYNC_UNROLL
    for (int j = 0; j < n; ++j) {
      M[j + j * n] += a.armature_[j];
      ROBOSYNC_UNROLL
      for (int k = j + 1; k < n; ++k) M[j + k * n] = M[k + j * n];  // exact symmetry
    }
  }

  template <int N>
  [[gnu::always_inline]] static void coriolis_matrix(const PlanarArm& a, const double* qd, double* C, int n_runtime) noexcept {
    const int n = N > 0 ? N : n_runtime;
    const double* c = a.cos_phi_.data();
    const double* sn = a.sin_phi_.data();
    double* phid = a.phid_.data();
    double w = 0.0;
    ROBOSYNC_UNROLL
    for (int s = 0; s < n; ++s) {
      w += qd[s];
      phid[s] = w;
    }
    ROBOSYNC_UNROLL
    for (int t = 0; t < n; ++t) {
      C[t + t * n] = 0.0;
      ROBOSYNC_UNROLL
      for (int s = t + 1; s < n; ++s) {
        // A_st sin(φ_s − φ_t), antisymmetric in (s, t).
        const double v = a.coupling_(s, t) * (sn[s] * c[t] - c[s] * sn[t]);
        C[s + t * n] = v * phid[t];
        C[t + s * n] = -v * phid[s];
      }
    }
    suffix_sum_both<N>(C, n);
  }

  template <int N>
  [[gnu::always_inline]] static void gravity(const PlanarArm& a, double* g, int n_runtime) noexcept {
    const int n = N > 0 ? N : n_runtime;
    if (a.plane_ == Plane::Horizontal) {
      ROBOSYNC_UNROLL
      for (int s = 0; s < n; ++s) g[s] = 0.0;
      return;
    }
    double acc = 0.0;
    ROBOSYNC_UNROLL
    for (int s = n - 1; s >= 0; --s) {
      acc += a.g0_ * a.moment_[s] * a.cos_phi_[s];
      g[s] = acc;
    }
  }

  /// M, C and g at once, on fixed-size scratch, then the solve: forward_dynamics' arithmetic to
  /// the bit without its dynamic-size loops and virtual calls.
  template <int N>
  static void forward_dynamics(const PlanarArm& a, const Vector& q, const Vector& qd, const Vector& u,
                               Vector& qdd) noexcept {
    a.absolute_angles(q);
    double M[N * N];
    double C[N * N];
    double g[N];
    double rhs[N];
    mass_matrix<N>(a, M, N);
    coriolis_matrix<N>(a, qd.data(), C, N);
    gravity<N>(a, g, N);
    detail::forward_rhs<N>(C, qd.data(), a.input_gain_.data(), u.data(), g, a.friction_.data(), rhs, N);
    detail::solve_small_spd<N>(M, rhs, N);
    ROBOSYNC_UNROLL
    for (int j = 0; j < N; ++j) qdd[j] = rhs[j];
  }

  template <int N>
  static void terms(const PlanarArm& a, const Vector& q, const Vector& qd, Matrix& M, Matrix& C,
                    Vector& g) noexcept {
    a.absolute_angles(q);
    mass_matrix<N>(a, M.data(), N);
    coriolis_matrix<N>(a, qd.data(), C.data(), N);
    gravity<N>(a, g.data(), N);
  }
};

PlanarLink PlanarLink::uniform_rod(double length, double mass) {
  PlanarLink link;
  link.length = length;
  link.mass = mass;
  link.com = 0.5 * length;
  link.inertia = mass * length * length / 12.0;
  return link;
}

PlanarArm::PlanarArm(std::vector<PlanarLink> links, Plane plane, double gravity_acceleration)
    : links_(std::move(links)), plane_(plane), g0_(gravity_acceleration) {
  validate(links_, g0_);
  const Eigen::Index n = static_cast<Eigen::Index>(links_.size());
  friction_.resize(n);
  input_gain_.resize(n);
  inertia_.resize(n);
  armature_.resize(n);
  length_.resize(n);
  moment_.resize(n);
  coupling_.resize(n, n);
  cos_phi_.setZero(n);
  sin_phi_.setZero(n);
  phid_.setZero(n);
  angles_of_.setZero(n);

  // mass_beyond(s) = Σ_{i>s} m_i.
  Vector mass_beyond(n);
  double acc = 0.0;
  for (Eigen::Index s = n - 1; s >= 0; --s) {
    mass_beyond(s) = acc;
    acc += links_[static_cast<std::size_t>(s)].mass;
  }
  for (Eigen::Index s = 0; s < n; ++s) {
    const PlanarLink& ls = links_[static_cast<std::size_t>(s)];
    friction_(s) = ls.friction;
    input_gain_(s) = ls.input_gain;
    inertia_(s) = ls.inertia;
    armature_(s) = ls.armature;
    length_(s) = ls.length;
    moment_(s) = ls.mass * ls.com + ls.length * mass_beyond(s);
    coupling_(s, s) = ls.mass * ls.com * ls.com + ls.length * ls.length * mass_beyond(s);
    for (Eigen::Index t = s + 1; t < n; ++t) {
      // s < t ≤ i: r_is = l_s; r_it = lc_t for i = t, l_t for i > t.
      const PlanarLink& lt = links_[static_cast<std::size_t>(t)];
      const double a = ls.length * (lt.mass * lt.com + lt.length * mass_beyond(t));
      coupling_(s, t) = a;
      coupling_(t, s) = a;
    }
  }
}

std::string PlanarArm::describe() const {
  std::ostringstream os;
  os << "PlanarArm(" << links_.size() << " links, "
     << (plane_ == Plane::Horizontal ? "horizontal" : "vertical, g0 = ") ;
  if (plane_ == Plane::Vertical) os << g0_;
  os << "; l =";
  for (const PlanarLink& k : links_) os << ' ' << k.length;
  os << " m; m =";
  for (const PlanarLink& k : links_) os << ' ' << k.mass;
  os << " kg)";
  return os.str();
}

void PlanarArm::absolute_angles(const Vector& q) const noexcept {
  if (angles_valid_ && angles_of_ == q) return;
  angles_of_ = q;  // same size: no allocation
  angles_valid_ = true;
  switch (q.size()) {
    case 1: return Kernels::angles<1>(*this, q.data(), 1);
    case 2: return Kernels::angles<2>(*this, q.data(), 2);
    case 3: return Kernels::angles<3>(*this, q.data(), 3);
    default: return Kernels::angles<0>(*this, q.data(), static_cast<int>(q.size()));
  }
}

void PlanarArm::mass_matrix(const Vector& q, Matrix& M) const noexcept {
  absolute_angles(q);
  Kernels::mass_matrix<0>(*this, M.data(), static_cast<int>(q.size()));
}

void PlanarArm::coriolis_matrix(const Vector& q, const Vector& qd, Matrix& C) const noexcept {
  absolute_angles(q);
  Kernels::coriolis_matrix<0>(*this, qd.data(), C.data(), static_cast<int>(q.size()));
}

void PlanarArm::gravity(const Vector& q, Vector& g) const noexcept {
  if (plane_ == Plane::Horizontal) {
    g.setZero();
    return;
  }
  absolute_angles(q);
  Kernels::gravity<0>(*this, g.data(), static_cast<int>(q.size()));
}

void PlanarArm::dynamics_terms(const Vector& q, const Vector& qd, Matrix& M, Matrix& C, Vector& g) const noexcept {
  switch (q.size()) {
    case 1: return Kernels::terms<1>(*this, q, qd, M, C, g);
    case 2: return Kernels::terms<2>(*this, q, qd, M, C, g);
    case 3: return Kernels::terms<3>(*this, q, qd, M, C, g);
    default: return RigidBodyModel::dynamics_terms(q, qd, M, C, g);
  }
}

void PlanarArm::forward_dynamics(const Vector& q, const Vector& qd, const Vector& u, Vector& qdd,
                                 DynamicsWorkspace& ws) const noexcept {
  switch (q.size()) {
    case 1: return Kernels::forward_dynamics<1>(*this, q, qd, u, qdd);
    case 2: return Kernels::forward_dynamics<2>(*this, q, qd, u, qdd);
    case 3: return Kernels::forward_dynamics<3>(*this, q, qd, u, qdd);
    default: return RigidBodyModel::forward_dynamics(q, qd, u, qdd, ws);
  }
}

double PlanarArm::potential_energy(const Vector& q) const noexcept {
  if (plane_ == Plane::Horizontal) return 0.0;
  absolute_angles(q);
  return g0_ * moment_.dot(sin_phi_);
}

Vector2 PlanarArm::end_effector(const Vector& q) const noexcept {
  absolute_angles(q);
  return {length_.dot(cos_phi_), length_.dot(sin_phi_)};
}

void PlanarArm::jacobian(const Vector& q, TaskJacobian& J) const noexcept {
  absolute_angles(q);
  double jx = 0.0;
  double jy = 0.0;
  for (Eigen::Index s = q.size() - 1; s >= 0; --s) {
    jx -= length_(s) * sin_phi_(s);
    jy += length_(s) * cos_phi_(s);
    J(0, s) = jx;
    J(1, s) = jy;
  }
}

Vector2 PlanarArm::jacobian_dot_times_qd(const Vector& q, const Vector& qd) const noexcept {
  absolute_angles(q);
  double w = 0.0;
  Vector2 a = Vector2::Zero();
  for (Eigen::Index s = 0; s < q.size(); ++s) {
    w += qd(s);
    const double c = length_(s) * w * w;
    a.x() -= c * cos_phi_(s);
    a.y() -= c * sin_phi_(s);
  }
  return a;
}

std::unique_ptr<RigidBodyModel> PlanarArm::clone() const { return std::make_unique<PlanarArm>(*this); }

PlanarArm make_seed_b_scara() {
  // Seed B, Table 1. J_m = ½ M_r R² (a solid rotor disc).
  constexpr double rotor_mass[2] = {0.5, 0.3};
  constexpr double rotor_radius[2] = {0.02, 0.01};
  constexpr double friction[2] = {8.83, 2.77};
  constexpr double gain[2] = {5.0, 2.0};
  std::vector<PlanarLink> links{PlanarLink::uniform_rod(0.25, 10.0), PlanarLink::uniform_rod(0.18, 7.0)};
  for (std::size_t i = 0; i < 2; ++i) {
    links[i].armature = 0.5 * rotor_mass[i] * rotor_radius[i] * rotor_radius[i];
    links[i].friction = friction[i];
    links[i].input_gain = gain[i];
  }
  return PlanarArm(std::move(links), Plane::Horizontal);
}

PlanarArm make_seed_c_redundant_arm() {
  return PlanarArm({PlanarLink::uniform_rod(0.30, 4.0), PlanarLink::uniform_rod(0.25, 2.5),
                    PlanarLink::uniform_rod(0.15, 1.0)},
                   Plane::Horizontal);
}

}  // namespace robosync::plants
