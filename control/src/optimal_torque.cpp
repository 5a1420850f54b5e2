#include "robosync/control/optimal_torque.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace robosync::control {
namespace {

using Gamma = Eigen::Matrix<double, 2, Eigen::Dynamic>;
using TallN2 = Eigen::Matrix<double, Eigen::Dynamic, 2>;

[[noreturn]] void refuse(const std::string& what) { throw std::invalid_argument("OptimalTorqueController: " + what); }

int checked_dof(const std::unique_ptr<plants::RigidBodyModel>& model) {
  if (!model) refuse("the model must not be null");
  if (model->dof() < 2) {
    std::ostringstream os;
    os << "the model has " << model->dof()
       << " joint(s); the task space is the 2-D end-effector position, which needs dof >= 2";
    refuse(os.str());
  }
  return model->dof();
}

void require_gain(const Vector2& gain, const char* name) {
  for (int k = 0; k < 2; ++k) {
    if (!(std::isfinite(gain[k]) && gain[k] > 0.0)) {
      std::ostringstream os;
      os << name << "[" << k << "] = " << gain[k]
         << " must be finite and > 0 (the task error equation ë + K_v ė + K_p e = 0 is stable only then)";
      refuse(os.str());
    }
  }
}

void validate(const OptimalTorqueParams& p, int n) {
  require_gain(p.kp, "kp");
  require_gain(p.kv, "kv");
  if (p.tau_max.size() != 0 && p.tau_max.size() != n) {
    std::ostringstream os;
    os << "tau_max has " << p.tau_max.size() << " entries, expected 0 (no limits) or the model's dof = " << n;
    refuse(os.str());
  }
  for (Eigen::Index k = 0; k < p.tau_max.size(); ++k) {
    if (!(p.tau_max[k] > 0.0)) {  // +inf is allowed (no limit on that joint); NaN is refused
      std::ostringstream os;
      os << "tau_max[" << k << "] (joint " << k + 1 << ") = " << p.tau_max[k] << " N m must be > 0 (or +inf: no limit)";
      refuse(os.str());
    }
  }
  if (p.null_space) {
    const NullSpaceSchedule& s = *p.null_space;
    if (!(std::isfinite(s.ks0) && s.ks0 >= 0.0)) {
      std::ostringstream os;
      os << "null_space.ks0 = " << s.ks0 << " J must be finite and >= 0";
      refuse(os.str());
    }
    if (!(std::isfinite(s.ks1) && s.ks1 > s.ks0)) {
      std::ostringstream os;
      os << "null_space.ks1 = " << s.ks1 << " J must be finite and > ks0 = " << s.ks0 << " (eq. 28 divides by ks1 - ks0)";
      refuse(os.str());
    }
    if (!(std::isfinite(s.k0) && s.k0 >= 0.0)) {
      std::ostringstream os;
      os << "null_space.k0 = " << s.k0 << " 1/s must be finite and >= 0";
      refuse(os.str());
    }
  }
  if (!(p.pinv.singular_ratio > 0.0 && p.pinv.singular_ratio < 1.0)) {
    std::ostringstream os;
    os << "pinv.singular_ratio = " << p.pinv.singular_ratio << " must be in (0, 1)";
    refuse(os.str());
  }
}

/// The SVD of a 2×n Γ through the 2×2 eigenproblem of ΓΓᵀ (closed form, no allocation):
/// ΓΓᵀ = U diag(σ²) Uᵀ, right singular vectors v_i = Γᵀ u_i / σ_i.
struct TaskSvd {
  Eigen::Matrix2d U;  ///< columns u_min, u_max
  Vector2 sigma;      ///< σ_min, σ_max
};

TaskSvd task_svd(const Eigen::Matrix2d& gamma_gamma_t) noexcept {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig;
  eig.computeDirect(gamma_gamma_t);  // ascending eigenvalues
  TaskSvd s;
  s.U = eig.eigenvectors();
  s.sigma = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return s;
}

/// λ² of the singularity-only damping (see PseudoInverseKind::DampedLeastSquares).
double damping_for(const TaskSvd& s, const PseudoInverseOptions& o) noexcept {
  if (o.kind == PseudoInverseKind::MoorePenrose) return 0.0;
  const double eps = o.singular_ratio * s.sigma[1];
  return s.sigma[0] >= eps ? 0.0 : eps * eps - s.sigma[0] * s.sigma[0];
}

/// Γ# = Γᵀ U diag(1/(σ² + λ²)) Uᵀ, written with Γᵀ = M⁻¹Jᵀ given (gamma_t, n×2).
template <typename GammaT>
void form_pinv(const GammaT& gamma_t, const TaskSvd& s, double lambda2, TallN2& pinv) noexcept {
  const Vector2 inv = (s.sigma.array().square() + lambda2).inverse().matrix();  // inf for a singular Γ undamped
  const Eigen::Matrix2d W = s.U * inv.asDiagonal() * s.U.transpose();
  pinv.noalias() = gamma_t * W;
}

}  // namespace

double null_space_gain(const NullSpaceSchedule& s, double ks) noexcept {
  if (ks <= s.ks0) return 0.0;
  if (ks <= s.ks1) return s.k0 * (ks - s.ks0) / (s.ks1 - s.ks0);
  return s.k0;
}

double task_pseudo_inverse(const Gamma& gamma, const PseudoInverseOptions& options, TallN2& pinv, double& sigma_min,
                           double& sigma_max) noexcept {
  Eigen::Matrix2d gg;
  gg.noalias() = gamma * gamma.transpose();
  const TaskSvd s = task_svd(gg);
  const double lambda2 = damping_for(s, options);
  form_pinv(gamma.transpose(), s, lambda2, pinv);
  sigma_min = s.sigma[0];
  sigma_max = s.sigma[1];
  return lambda2;
}

OptimalTorqueController::OptimalTorqueController(std::unique_ptr<plants::RigidBodyModel> model,
                                                 OptimalTorqueParams params)
    : model_(std::move(model)),
      params_(std::move(params)),
      n_(checked_dof(model_)),
      ws_(n_),
      J_(2, n_),
      MinvJt_(n_, 2),
      pinv_(n_, 2),
      V_(n_, 2),
      nl_(Vector::Zero(n_)),
      tmp_(Vector::Zero(n_)) {
  validate(params_, n_);
}

std::string OptimalTorqueController::describe() const {
  std::ostringstream os;
  os << "optimal torque (seed C), kp [" << params_.kp.transpose() << "], kv [" << params_.kv.transpose() << "], "
     << (params_.pinv.kind == PseudoInverseKind::MoorePenrose ? "Moore-Penrose" : "damped least squares")
     << " pseudo-inverse";
  if (params_.pinv.kind == PseudoInverseKind::DampedLeastSquares) os << " (ratio " << params_.pinv.singular_ratio << ")";
  if (params_.null_space) {
    os << ", null-space damping Ks0 " << params_.null_space->ks0 << " J, Ks1 " << params_.null_space->ks1 << " J, k0 "
       << params_.null_space->k0 << " 1/s";
  } else {
    os << ", no null-space damping";
  }
  if (params_.tau_max.size() > 0) os << ", tau_max [" << params_.tau_max.transpose() << "] N m";
  os << ", model " << model_->describe();
  return os.str();
}

OptimalTorqueDiagnostics OptimalTorqueController::make_diagnostics() const {
  OptimalTorqueDiagnostics d;
  for (Vector* v : {&d.tau, &d.tau_star, &d.tau_null, &d.qd_null, &d.qdd_expected}) *v = Vector::Zero(n_);
  return d;
}

OptimalTorqueStatus OptimalTorqueController::update(const TaskReference& ref, const Vector& q, const Vector& qd,
                                                    Vector& u, OptimalTorqueDiagnostics& diag) noexcept {
  const bool sized = u.size() == n_ && diag.tau.size() == n_ && diag.tau_star.size() == n_ &&
                     diag.tau_null.size() == n_ && diag.qd_null.size() == n_ && diag.qdd_expected.size() == n_;
  if (!sized || q.size() != n_ || qd.size() != n_ || !q.allFinite() || !qd.allFinite() || !ref.x.allFinite() ||
      !ref.xd.allFinite() || !ref.xdd.allFinite() || !ref.own_accel_gain.allFinite()) {
    if (u.size() == n_) u.setZero();
    return OptimalTorqueStatus::BadInput;
  }
  const Vector& B = model_->viscous_friction();

  // Dynamics: M, n = C q̇ + g + B q̇ (eq. 1 with the model's friction) and Γᵀ = M⁻¹Jᵀ (eq. 11).
  model_->dynamics_terms(q, qd, ws_.M, ws_.C, ws_.g);
  nl_.noalias() = ws_.C * qd;
  nl_ += ws_.g;
  nl_.array() += B.array() * qd.array();
  ws_.llt.compute(ws_.M);
  model_->jacobian(q, J_);
  MinvJt_ = J_.transpose();
  ws_.llt.solveInPlace(MinvJt_);

  Eigen::Matrix2d gg;
  gg.noalias() = MinvJt_.transpose() * MinvJt_;
  const TaskSvd svd = task_svd(gg);
  diag.damping = damping_for(svd, params_.pinv);
  form_pinv(MinvJt_, svd, diag.damping, pinv_);
  diag.sigma_min = svd.sigma[0];
  diag.sigma_max = svd.sigma[1];

  // Orthonormal basis of the row space of Γ, from the better-conditioned direction first; a
  // direction with σ below round-off is treated as null (Γ has lost rank there).
  int rank = 0;
  const double tiny = 1e-12 * std::max(svd.sigma[1], std::numeric_limits<double>::min());
  for (int i = 1; i >= 0; --i) {
    if (svd.sigma[i] <= tiny) continue;
    tmp_.noalias() = MinvJt_ * svd.U.col(i);
    for (int k = 0; k < rank; ++k) tmp_ -= V_.col(k) * V_.col(k).dot(tmp_);
    const double norm = tmp_.norm();
    if (norm <= 1e-12 * svd.sigma[i]) continue;
    V_.col(rank++) = tmp_ / norm;
  }
  // N v = v − V Vᵀ v: the orthogonal projector onto N(Γ), = I − Γ#Γ for Moore–Penrose.
  const auto project_null = [&](Vector& v) {
    for (int k = 0; k < rank; ++k) v -= V_.col(k) * V_.col(k).dot(v);
  };

  // Task state and the closed-loop reference (eq. 12).
  diag.x = model_->end_effector(q);
  diag.xd.noalias() = J_ * qd;
  const Vector2 jdot_qd = model_->jacobian_dot_times_qd(q, qd);
  diag.error = ref.x - diag.x;
  const Vector2 pd = params_.kv.cwiseProduct(ref.xd - diag.xd) + params_.kp.cwiseProduct(diag.error);
  // ẍ = ẍ_r + PD for an exact model (ΓΓ# = I), and ẍ_r = ẍ_base − S ẍ, so ẍ = (ẍ_base + PD)/(1 + S).
  const Vector2 xdd_closed = (ref.xdd + pd).cwiseQuotient(Vector2::Ones() + ref.own_accel_gain);
  diag.xdd_ref = ref.xdd - ref.own_accel_gain.cwiseProduct(xdd_closed);
  Vector2 gamma_n;
  gamma_n.noalias() = MinvJt_.transpose() * nl_;
  diag.xdd_star = diag.xdd_ref + (gamma_n - jdot_qd) + pd;

  // τ* = Γ# ẍ* (eq. 14) and the null-space velocity and energy (eqs. 18, 24).
  diag.tau_star.noalias() = pinv_ * diag.xdd_star;
  diag.qd_null = qd;
  project_null(diag.qd_null);
  tmp_.noalias() = ws_.M * diag.qd_null;
  diag.ks = 0.5 * diag.qd_null.dot(tmp_);

  // τ_n = −k_n M q̇_n (eq. 25) with k_n from (28), entering through the projector (eq. 13).
  diag.kn = params_.null_space ? null_space_gain(*params_.null_space, diag.ks) : 0.0;
  diag.tau_null = -diag.kn * tmp_;
  project_null(diag.tau_null);

  diag.tau = diag.tau_star + diag.tau_null;
  diag.saturated_joints = 0;
  for (Eigen::Index k = 0; k < params_.tau_max.size(); ++k) {
    const double lim = params_.tau_max[k];
    if (std::abs(diag.tau[k]) >= lim) {  // at the limit counts: the actuator is saturated
      diag.tau[k] = std::copysign(lim, diag.tau[k]);
      ++diag.saturated_joints;
    }
  }
  diag.saturated = diag.saturated_joints > 0;

  // What the model predicts under the torque actually applied (the agent publishes it).
  diag.qdd_expected = diag.tau - nl_;
  ws_.llt.solveInPlace(diag.qdd_expected);
  diag.xdd_expected.noalias() = J_ * diag.qdd_expected;
  diag.xdd_expected += jdot_qd;

  u.array() = diag.tau.array() / model_->input_gain().array();
  if (!u.allFinite() || !diag.qdd_expected.allFinite()) {
    u.setZero();
    return OptimalTorqueStatus::NonFiniteOutput;
  }
  return OptimalTorqueStatus::Ok;
}

}  // namespace robosync::control
