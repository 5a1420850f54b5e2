// Model-independent dynamics algorithms on a preallocated workspace (Pinocchio's model/data
// split): nothing here allocates once the workspace exists.

#include "robosync/plants/rigid_body_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace robosync::plants {

namespace {
int checked_size(int n) {
  if (n < 1) {
    throw std::invalid_argument("DynamicsWorkspace: dof = " + std::to_string(n) + " is invalid (must be >= 1)");
  }
  return n;
}
/// M x = b for a symmetric positive definite M of up to 3×3, in place (M's lower triangle
/// becomes its Cholesky factor L, b becomes x): Eigen's LLT (unblocked, lower) and its two
/// triangular solves operation for operation, without the dynamic-size machinery around them,
/// which costs more than the arithmetic at this size. Up to 3×3 every sum in those algorithms
/// has at most two terms, so the order Eigen's vectorized reductions add in cannot change a bit:
/// the results are Eigen's exactly (tests/unit/plants/rigid_body_model_test.cpp checks it).
void solve_small_spd(Matrix& A, Vector& b) noexcept {
  // Each sum starts from its first term, as Eigen's reductions do (0.0 + −0.0 would be +0.0).
  const Eigen::Index n = A.rows();
  for (Eigen::Index k = 0; k < n; ++k) {
    double x = A(k, k);
    if (k > 0) {
      double sq = A(k, 0) * A(k, 0);
      for (Eigen::Index j = 1; j < k; ++j) sq += A(k, j) * A(k, j);
      x -= sq;
    }
    if (x <= 0.0) break;  // not positive definite: Eigen stops here too and solves with what it has
    A(k, k) = x = std::sqrt(x);
    for (Eigen::Index i = k + 1; i < n; ++i) {
      if (k > 0) {
        double dot = A(i, 0) * A(k, 0);
        for (Eigen::Index j = 1; j < k; ++j) dot += A(i, j) * A(k, j);
        A(i, k) -= dot;
      }
      A(i, k) /= x;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {  // L y = b, column by column
    if (b(i) == 0.0) continue;  // as Eigen: a zero stays (and keeps its sign)
    b(i) /= A(i, i);
    for (Eigen::Index s = i + 1; s < n; ++s) b(s) -= b(i) * A(s, i);
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {  // Lᵀ x = y, row by row from the last
    if (i + 1 < n) {
      double dot = A(i + 1, i) * b(i + 1);
      for (Eigen::Index j = i + 2; j < n; ++j) dot += A(j, i) * b(j);
      b(i) -= dot;
    }
    if (b(i) != 0.0) b(i) /= A(i, i);
  }
}

}  // namespace

DynamicsWorkspace::DynamicsWorkspace(int n)
    : M(Matrix::Zero(checked_size(n), n)), C(Matrix::Zero(n, n)), g(Vector::Zero(n)), rhs(Vector::Zero(n)), L(Matrix::Zero(n, n)),
      llt(n) {}

void solve_spd(const Matrix& M, Vector& b, DynamicsWorkspace& ws) noexcept {
  if (M.rows() <= 3) {
    ws.L = M;  // same size: no allocation
    solve_small_spd(ws.L, b);
    return;
  }
  ws.llt.compute(M);
  ws.llt.solveInPlace(b);
}

void forward_dynamics(const RigidBodyModel& model, const Vector& q, const Vector& qd, const Vector& u,
                      Vector& qdd, DynamicsWorkspace& ws) noexcept {
  model.mass_matrix(q, ws.M);
  model.coriolis_matrix(q, qd, ws.C);
  model.gravity(q, ws.g);
  // rhs = K u − C q̇ − g − B q̇
  ws.rhs.noalias() = -ws.C.lazyProduct(qd);  // coefficient-based: no GEMV dispatch for tiny n
  ws.rhs.array() += model.input_gain().array() * u.array() - ws.g.array() -
                    model.viscous_friction().array() * qd.array();
  solve_spd(ws.M, ws.rhs, ws);
  qdd = ws.rhs;
}

void inverse_dynamics(const RigidBodyModel& model, const Vector& q, const Vector& qd, const Vector& qdd,
                      Vector& u, DynamicsWorkspace& ws) noexcept {
  model.mass_matrix(q, ws.M);
  model.coriolis_matrix(q, qd, ws.C);
  model.gravity(q, ws.g);
  ws.rhs.noalias() = ws.M.lazyProduct(qdd) + ws.C.lazyProduct(qd);
  ws.rhs.array() += ws.g.array() + model.viscous_friction().array() * qd.array();
  u.array() = ws.rhs.array() / model.input_gain().array();
}

double kinetic_energy(const RigidBodyModel& model, const Vector& q, const Vector& qd,
                      DynamicsWorkspace& ws) noexcept {
  model.mass_matrix(q, ws.M);
  ws.rhs.noalias() = ws.M.lazyProduct(qd);
  return 0.5 * qd.dot(ws.rhs);
}

}  // namespace robosync::plants
