#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <memory>
#include <string>

namespace robosync::plants {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using Vector2 = Eigen::Vector2d;
using TaskJacobian = Eigen::Matrix<double, 2, Eigen::Dynamic>;

struct DynamicsWorkspace;

/// An n-DOF rigid-body manipulator in the form used by all three seeds:
///
///   M(q) q̈ + C(q, q̇) q̇ + g(q) + B q̇ = K u                        (seed A, eq. 1; seed B, eqs. 1+2)
///
/// M is symmetric positive definite (it includes any actuator armature), C is the Christoffel
/// form (so Ṁ − 2C is skew-symmetric), B is diagonal viscous friction and K a diagonal actuator
/// gain (joint torque τ = K u; K = 1 for a torque-controlled arm, k_i of seed B's servo model).
/// The task space is the planar end-effector position x = f(q) ∈ R².
///
/// Every output argument must already have its size (n, n×n or 2×n): the kernels never
/// allocate, so they can run inside a real-time loop. A model keeps scratch space of its own and
/// is therefore not safe to share between threads: give each agent its own copy.
class RigidBodyModel {
 public:
  virtual ~RigidBodyModel() = default;

  [[nodiscard]] virtual int dof() const noexcept = 0;
  [[nodiscard]] virtual std::string describe() const = 0;

  virtual void mass_matrix(const Vector& q, Matrix& M) const noexcept = 0;
  /// C(q, q̇) with c_kj = Σ_i Γ_ijk q̇_i, Γ_ijk = ½(∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k).
  virtual void coriolis_matrix(const Vector& q, const Vector& qd, Matrix& C) const noexcept = 0;
  virtual void gravity(const Vector& q, Vector& g) const noexcept = 0;
  /// M, C and g at one (q, q̇): the three calls above, which a model may fuse (PlanarArm does up
  /// to three links); the result must be theirs to the bit.
  virtual void dynamics_terms(const Vector& q, const Vector& qd, Matrix& M, Matrix& C, Vector& g) const noexcept;
  /// q̈ = M⁻¹(K u − C q̇ − g − B q̇) on ws (the free forward_dynamics below calls this). The default
  /// composes dynamics_terms and solve_spd; a model may fuse it, to the bit the same.
  virtual void forward_dynamics(const Vector& q, const Vector& qd, const Vector& u, Vector& qdd,
                                DynamicsWorkspace& ws) const noexcept;
  /// Diagonal of B.
  [[nodiscard]] virtual const Vector& viscous_friction() const noexcept = 0;
  /// Diagonal of K.
  [[nodiscard]] virtual const Vector& input_gain() const noexcept = 0;

  [[nodiscard]] virtual double potential_energy(const Vector& q) const noexcept = 0;

  [[nodiscard]] virtual Vector2 end_effector(const Vector& q) const noexcept = 0;
  virtual void jacobian(const Vector& q, TaskJacobian& J) const noexcept = 0;
  /// J̇(q, q̇) q̇, so that ẍ = J q̈ + J̇ q̇.
  [[nodiscard]] virtual Vector2 jacobian_dot_times_qd(const Vector& q, const Vector& qd) const noexcept = 0;

  /// A copy with its own scratch space (for a controller's model, a second agent, ...).
  [[nodiscard]] virtual std::unique_ptr<RigidBodyModel> clone() const = 0;
};

/// Preallocated storage for the dynamics algorithms below (Pinocchio's model/data split).
struct DynamicsWorkspace {
  explicit DynamicsWorkspace(int n);
  Matrix M;
  Matrix C;
  Vector g;
  Vector rhs;
  Eigen::LLT<Matrix> llt;
};

/// Solves M x = b in place (b becomes x) for a symmetric positive definite M of ws's size:
/// exactly (bit for bit) what Eigen's LLT gives, with a direct small Cholesky up to 3×3 (where
/// Eigen's dynamic-size machinery costs more than the arithmetic) and Eigen's LLT above. No
/// allocation.
void solve_spd(const Matrix& M, Vector& b, DynamicsWorkspace& ws) noexcept;

/// res += alpha · A x for a square A, summed as Eigen's matrix-vector product does (each row's
/// sum from +0.0 in column order, then scaled and added), so it gives Eigen's bits, without the
/// dispatch that costs more than the arithmetic for a few joints. No allocation.
inline void add_product(const Matrix& A, const Vector& x, double alpha, Vector& res) noexcept {
  const Eigen::Index n = A.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    double acc = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) acc += A(i, j) * x(j);
    res(i) += acc * alpha;
  }
}

/// q̈ = M⁻¹(K u − C q̇ − g − B q̇). No allocation. ws is scratch: what it holds afterwards is
/// unspecified (a fused model need not write M, C or g there).
void forward_dynamics(const RigidBodyModel& model, const Vector& q, const Vector& qd, const Vector& u,
                      Vector& qdd, DynamicsWorkspace& ws) noexcept;

/// u = K⁻¹(M q̈ + C q̇ + g + B q̇). No allocation.
void inverse_dynamics(const RigidBodyModel& model, const Vector& q, const Vector& qd, const Vector& qdd,
                      Vector& u, DynamicsWorkspace& ws) noexcept;

/// T = ½ q̇ᵀ M q̇.
[[nodiscard]] double kinetic_energy(const RigidBodyModel& model, const Vector& q, const Vector& qd,
                                    DynamicsWorkspace& ws) noexcept;

}  // namespace robosync::plants
