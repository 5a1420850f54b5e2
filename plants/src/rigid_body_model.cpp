// Model-independent dynamics algorithms on a preallocated workspace (Pinocchio's model/data
// split): nothing here allocates once the workspace exists.

#include "robosync/plants/rigid_body_model.hpp"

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
}  // namespace

DynamicsWorkspace::DynamicsWorkspace(int n)
    : M(Matrix::Zero(checked_size(n), n)), C(Matrix::Zero(n, n)), g(Vector::Zero(n)), rhs(Vector::Zero(n)), llt(n) {}

void forward_dynamics(const RigidBodyModel& model, const Vector& q, const Vector& qd, const Vector& u,
                      Vector& qdd, DynamicsWorkspace& ws) noexcept {
  model.mass_matrix(q, ws.M);
  model.coriolis_matrix(q, qd, ws.C);
  model.gravity(q, ws.g);
  // rhs = K u − C q̇ − g − B q̇
  ws.rhs.noalias() = -ws.C.lazyProduct(qd);  // coefficient-based: no GEMV dispatch for tiny n
  ws.rhs.array() += model.input_gain().array() * u.array() - ws.g.array() -
                    model.viscous_friction().array() * qd.array();
  ws.llt.compute(ws.M);
  ws.llt.solveInPlace(ws.rhs);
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
