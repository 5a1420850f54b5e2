// Model-independent dynamics algorithms on a preallocated workspace (Pinocchio's model/data
// split): nothing here allocates once the workspace exists.

#include "robosync/plants/rigid_body_model.hpp"

#include "small_spd.hpp"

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
template <int N>
void solve_fixed(const Matrix& M, Vector& b) noexcept {
  double L[N * N];
  for (int k = 0; k < N * N; ++k) L[k] = M.data()[k];
  detail::solve_small_spd<N>(L, b.data(), N);
}

}  // namespace

DynamicsWorkspace::DynamicsWorkspace(int n)
    : M(Matrix::Zero(checked_size(n), n)), C(Matrix::Zero(n, n)), g(Vector::Zero(n)), rhs(Vector::Zero(n)),
      llt(n) {}

void solve_spd(const Matrix& M, Vector& b, DynamicsWorkspace& ws) noexcept {
  switch (M.rows()) {
    case 1: return solve_fixed<1>(M, b);
    case 2: return solve_fixed<2>(M, b);
    case 3: return solve_fixed<3>(M, b);
    default: break;
  }
  ws.llt.compute(M);
  ws.llt.solveInPlace(b);
}

void RigidBodyModel::dynamics_terms(const Vector& q, const Vector& qd, Matrix& M, Matrix& C, Vector& g) const noexcept {
  mass_matrix(q, M);
  coriolis_matrix(q, qd, C);
  gravity(q, g);
}

void RigidBodyModel::forward_dynamics(const Vector& q, const Vector& qd, const Vector& u, Vector& qdd,
                                      DynamicsWorkspace& ws) const noexcept {
  dynamics_terms(q, qd, ws.M, ws.C, ws.g);
  // rhs = K u − C q̇ − g − B q̇
  detail::forward_rhs<0>(ws.C.data(), qd.data(), input_gain().data(), u.data(), ws.g.data(), viscous_friction().data(),
                         ws.rhs.data(), dof());
  solve_spd(ws.M, ws.rhs, ws);
  qdd = ws.rhs;
}

void forward_dynamics(const RigidBodyModel& model, const Vector& q, const Vector& qd, const Vector& u,
                      Vector& qdd, DynamicsWorkspace& ws) noexcept {
  model.forward_dynamics(q, qd, u, qdd, ws);
}

void inverse_dynamics(const RigidBodyModel& model, const Vector& q, const Vector& qd, const Vector& qdd,
                      Vector& u, DynamicsWorkspace& ws) noexcept {
  model.dynamics_terms(q, qd, ws.M, ws.C, ws.g);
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
