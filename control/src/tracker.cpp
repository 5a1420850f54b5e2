#include "robosync/control/tracker.hpp"

#include <stdexcept>

namespace robosync::control {

const char* to_string(CouplingSpace s) noexcept { return s == CouplingSpace::Task ? "task" : "joint"; }

JointSpaceTracker::JointSpaceTracker(std::unique_ptr<JointController> controller) : controller_(std::move(controller)) {
  if (!controller_) throw std::invalid_argument("joint-space tracker: no controller");
}

void JointSpaceTracker::coordinates(const Vector& q, const Vector& qd, Vector& y, Vector& yd) noexcept {
  y = q;
  yd = qd;
}

ControlStatus JointSpaceTracker::update(const ControlInput& in, Vector& u, Vector& qdd_expected,
                                        Vector& ydd_expected) noexcept {
  const ControlStatus st = controller_->update(in, u, qdd_expected);
  ydd_expected = qdd_expected;
  return st;
}

TaskSpaceTracker::TaskSpaceTracker(std::unique_ptr<OptimalTorqueController> controller)
    : controller_(std::move(controller)) {
  if (!controller_) throw std::invalid_argument("task-space tracker: no controller");
  diag_ = controller_->make_diagnostics();
  J_.setZero(2, controller_->dof());
}

void TaskSpaceTracker::coordinates(const Vector& q, const Vector& qd, Vector& y, Vector& yd) noexcept {
  // The agent couples on x before the controller runs (x_ri needs the arm's own x), so the
  // kinematics are evaluated here too; the controller recomputes them from the same q.
  const auto& model = controller_->model();
  y = model.end_effector(q);
  model.jacobian(q, J_);
  yd.noalias() = J_ * qd;
}

ControlStatus TaskSpaceTracker::update(const ControlInput& in, Vector& u, Vector& qdd_expected,
                                       Vector& ydd_expected) noexcept {
  CoupledReference& r = *in.reference;
  TaskReference ref;
  ref.x = r.q;
  ref.xd = r.qd;
  ref.xdd = r.qdd_base;
  ref.own_accel_gain = r.own_accel_gain;
  const OptimalTorqueStatus st = controller_->update(ref, *in.q, *in.qd, u, diag_);
  if (st != OptimalTorqueStatus::Ok) return ControlStatus::NonFiniteOutput;
  r.qdd = diag_.xdd_ref;
  qdd_expected = diag_.qdd_expected;
  ydd_expected = diag_.xdd_expected;
  return u.allFinite() ? ControlStatus::Ok : ControlStatus::NonFiniteOutput;
}

}  // namespace robosync::control
