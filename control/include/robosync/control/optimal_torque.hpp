#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "robosync/plants/rigid_body_model.hpp"

namespace robosync::control {

using Vector = Eigen::VectorXd;
using Vector2 = Eigen::Vector2d;
using Matrix = Eigen::MatrixXd;

/// The task-space reference of one control step: x_r, ẋ_r and ẍ_r in the arm's plane [m, m/s,
/// m/s²]. For a task-space coupled reference (ẍ_r = ẍ_base − S ⊙ ẍ, which needs the arm's own
/// ẍ, the algebraic loop of docs/control.md §3 in task space) set `xdd` = ẍ_base and
/// `own_accel_gain` = S: update() then resolves ẍ from the closed loop and reports the resolved
/// ẍ_r in the diagnostics. With S = 0 (the default) `xdd` is ẍ_r itself.
struct TaskReference {
  Vector2 x = Vector2::Zero();
  Vector2 xd = Vector2::Zero();
  Vector2 xdd = Vector2::Zero();
  Vector2 own_accel_gain = Vector2::Zero();
};

/// The k_n schedule of seed C, eq. (28): k_n = 0 for K_s ≤ Ks0, linear from 0 to k0 on
/// (Ks0, Ks1], k0 above Ks1. K_s in joules, k0 in 1/s.
struct NullSpaceSchedule {
  double ks0 = 1.0;
  double ks1 = 2.0;
  double k0 = 20.0;
};

/// k_n(K_s) of eq. (28). Continuous in K_s; assumes ks1 > ks0 (checked by the controller).
[[nodiscard]] double null_space_gain(const NullSpaceSchedule& s, double ks) noexcept;

/// How Γ# is formed from Γ = J M⁻¹ (2×n).
enum class PseudoInverseKind {
  /// Γᵀ(ΓΓᵀ)⁻¹. Exact (ΓΓ# = I) and unbounded as σ_min(Γ) → 0.
  MoorePenrose,
  /// Γᵀ(ΓΓᵀ + λ²I)⁻¹ with a damping that acts only near a singularity: with ε = ratio · σ_max,
  /// λ² = 0 while σ_min ≥ ε and λ² = ε² − σ_min² below (so the smallest eigenvalue of
  /// ΓΓᵀ + λ²I never drops under ε²). Equal to Moore–Penrose away from singularities, continuous
  /// across the threshold, ‖Γ#‖ ≤ 1/ε everywhere. The default.
  DampedLeastSquares,
};

struct PseudoInverseOptions {
  PseudoInverseKind kind = PseudoInverseKind::DampedLeastSquares;
  /// ε / σ_max, in (0, 1): the damping starts when cond(Γ) = σ_max/σ_min exceeds 1/ratio.
  double singular_ratio = 1e-3;
};

/// Parameters of OptimalTorqueController.
struct OptimalTorqueParams {
  Vector2 kp = Vector2::Constant(40000.0);  ///< K_p diagonal [1/s²], > 0
  Vector2 kv = Vector2::Constant(400.0);    ///< K_v diagonal [1/s], > 0
  /// Per-joint torque limit |τ_i| ≤ tau_max_i [N m] (joint torque, before the actuator gain);
  /// size n, each > 0 (+inf: no limit on that joint). Empty: no limits.
  Vector tau_max;
  /// The null-space damping of eqs. (25)+(28); nullopt: τ* alone (seed C, simulation 1).
  std::optional<NullSpaceSchedule> null_space;
  PseudoInverseOptions pinv;
};

/// What one update() computed, for logging, plots and the agent (which publishes x, ẋ and the
/// expected ẍ). Sized by the controller's make_diagnostics(); update() never resizes it.
struct OptimalTorqueDiagnostics {
  Vector2 x = Vector2::Zero();             ///< end-effector position f(q)
  Vector2 xd = Vector2::Zero();            ///< J q̇
  Vector2 xdd_expected = Vector2::Zero();  ///< J q̈ + J̇ q̇ under the applied (saturated) τ, model's q̈
  Vector2 xdd_ref = Vector2::Zero();       ///< ẍ_r after resolving own_accel_gain
  Vector2 error = Vector2::Zero();         ///< e = x_r − x
  Vector2 xdd_star = Vector2::Zero();      ///< ẍ* of eq. (12)
  Vector tau;                              ///< τ applied (after saturation) [N m]
  Vector tau_star;                         ///< τ* = Γ# ẍ*, eq. (14)
  Vector tau_null;                         ///< (I − Γ#Γ) τ_n, the null-space part of eq. (13)
  Vector qd_null;                          ///< q̇_n = (I − Γ#Γ) q̇, eq. (18)
  Vector qdd_expected;                     ///< M⁻¹(τ − n) under the applied τ
  double ks = 0.0;                         ///< K_s = ½ q̇_nᵀ M q̇_n, eq. (24) [J]
  double kn = 0.0;                         ///< k_n of eq. (28) this step (0 without null-space damping)
  double sigma_min = 0.0;                  ///< singular values of Γ
  double sigma_max = 0.0;
  double damping = 0.0;                    ///< λ² of the damped pseudo-inverse (0: Moore–Penrose)
  int saturated_joints = 0;                ///< joints clamped at ±tau_max this step
  bool saturated = false;                  ///< saturated_joints > 0
};

enum class OptimalTorqueStatus {
  Ok,
  BadInput,        ///< q or q̇ of the wrong size or not finite, or a non-finite reference: u = 0
  NonFiniteOutput, ///< τ would be NaN/Inf (e.g. a singular Γ with plain Moore–Penrose): u = 0
};

/// Optimal torque control of a (possibly redundant) arm in its planar task space, seed C:
///
///   Γ = J M⁻¹                                                          (11)
///   ẍ* = ẍ_r + [Γ n − J̇ q̇] + [K_v ė + K_p e],   e = x_r − x,  n = C q̇ + g + B q̇   (12)
///   τ = Γ# ẍ* + (I − Γ#Γ) τ_n,   τ_n = −k_n M q̇_n,   k_n from (28)     (13), (25)
///   q̇_n = (I − Γ#Γ) q̇,   K_s = ½ q̇_nᵀ M q̇_n                           (18), (24)
///
/// then τ is clamped per joint to ±tau_max and u = τ ./ K (the model's input gain).
///
/// The null-space projector is the orthogonal projector onto N(Γ), N = I − Σ v_i v_iᵀ over the
/// right singular vectors of Γ, whatever Γ# is: it equals I − Γ#Γ for Moore–Penrose, stays a true
/// projector (‖N‖ = 1) when Γ# is damped, and N Γᵀ = 0 keeps eq. (19) (τ* does no work on q̇_n) and
/// Γ N τ_n = 0 (the damping torque never disturbs the task) exact even where the damping acts.
/// For n = 2 (SCARA) the null space is empty, N = 0 and Γ# = Γ⁻¹ away from singularities.
///
/// Real-time safe: update() is noexcept and allocates nothing. One controller per arm (it owns
/// its model's scratch).
class OptimalTorqueController {
 public:
  /// Throws std::invalid_argument naming the parameter and its valid range: null model, a task
  /// space other than the plane, kp/kv not finite > 0, tau_max of the wrong size or not > 0,
  /// ks0 < 0, ks1 ≤ ks0, k0 < 0 or not finite, singular_ratio outside (0, 1).
  OptimalTorqueController(std::unique_ptr<plants::RigidBodyModel> model, OptimalTorqueParams params);

  [[nodiscard]] int dof() const noexcept { return n_; }
  [[nodiscard]] const OptimalTorqueParams& params() const noexcept { return params_; }
  [[nodiscard]] const plants::RigidBodyModel& model() const noexcept { return *model_; }
  [[nodiscard]] std::string describe() const;
  /// Diagnostics with every vector sized for this controller.
  [[nodiscard]] OptimalTorqueDiagnostics make_diagnostics() const;

  /// One control step: u (size dof, preallocated) is the actuator command. On a status other
  /// than Ok, u is zero and must still not be trusted by a caller that can stop instead.
  OptimalTorqueStatus update(const TaskReference& ref, const Vector& q, const Vector& qd, Vector& u,
                             OptimalTorqueDiagnostics& diag) noexcept;

 private:
  std::unique_ptr<plants::RigidBodyModel> model_;
  OptimalTorqueParams params_;
  int n_;
  plants::DynamicsWorkspace ws_;
  plants::TaskJacobian J_;
  Eigen::Matrix<double, Eigen::Dynamic, 2> MinvJt_;  ///< M⁻¹ Jᵀ = Γᵀ
  Eigen::Matrix<double, Eigen::Dynamic, 2> pinv_;    ///< Γ#
  Eigen::Matrix<double, Eigen::Dynamic, 2> V_;       ///< right singular vectors of Γ (columns)
  Vector nl_;                                        ///< n = C q̇ + g + B q̇
  Vector tmp_;
};

/// Γ# of a 2×n Γ per `options`, and the singular values; exposed for tests and tools. No
/// allocation when `pinv` already has n×2. Returns λ².
double task_pseudo_inverse(const Eigen::Matrix<double, 2, Eigen::Dynamic>& gamma, const PseudoInverseOptions& options,
                           Eigen::Matrix<double, Eigen::Dynamic, 2>& pinv, double& sigma_min,
                           double& sigma_max) noexcept;

}  // namespace robosync::control
