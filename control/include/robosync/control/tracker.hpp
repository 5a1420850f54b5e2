#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "robosync/control/controller.hpp"
#include "robosync/control/coupling.hpp"
#include "robosync/control/optimal_torque.hpp"

namespace robosync::control {

/// The coordinates a swarm couples and tracks (a swarm setting, docs/task-space.md).
enum class CouplingSpace {
  Joint,  ///< q_ri = q_d − Σ K_ij (q_i − q_j): every robot has the same joints
  Task,   ///< x_ri = x_d − Σ K_ij (x_i − x_j) on the planar end-effector: joint counts may differ
};

[[nodiscard]] const char* to_string(CouplingSpace s) noexcept;

/// What an agent needs from its local controller, whatever the coupling space: the arm's own
/// coupled coordinates y (q or x) and the command that makes y track the coupled reference y_ri.
/// The agent's step (validation, prediction, coupling) is written once against this; the two
/// implementations below only differ in what y is and which controller runs.
///
/// Real-time safe like JointController: coordinates() and update() are noexcept and allocate
/// nothing once constructed.
class CoupledTracker {
 public:
  virtual ~CoupledTracker() = default;
  [[nodiscard]] virtual CouplingSpace space() const noexcept = 0;
  /// Joints of the arm (size of q, q̇, u).
  [[nodiscard]] virtual int dof() const noexcept = 0;
  /// Coupled coordinates (size of y: dof() in joint space, 2 in task space).
  [[nodiscard]] virtual int dim() const noexcept = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
  /// y and ẏ from the measured joint state (q, q̇ sized dof()); y, yd sized dim().
  virtual void coordinates(const Vector& q, const Vector& qd, Vector& y, Vector& yd) noexcept = 0;
  /// The command u (size dof) tracking `in.reference` (sized dim; its qdd is resolved here), the
  /// joint acceleration expected under it (dof) and the coupled-coordinate acceleration ÿ
  /// expected (dim), which the agent publishes for its peers.
  virtual ControlStatus update(const ControlInput& in, Vector& u, Vector& qdd_expected,
                               Vector& ydd_expected) noexcept = 0;
};

/// Joint space: y = q, and a JointController tracks q_ri.
class JointSpaceTracker final : public CoupledTracker {
 public:
  /// Throws std::invalid_argument on a null controller.
  explicit JointSpaceTracker(std::unique_ptr<JointController> controller);
  [[nodiscard]] CouplingSpace space() const noexcept override { return CouplingSpace::Joint; }
  [[nodiscard]] int dof() const noexcept override { return controller_->dof(); }
  [[nodiscard]] int dim() const noexcept override { return controller_->dof(); }
  [[nodiscard]] std::string describe() const override { return controller_->describe(); }
  void coordinates(const Vector& q, const Vector& qd, Vector& y, Vector& yd) noexcept override;
  ControlStatus update(const ControlInput& in, Vector& u, Vector& qdd_expected, Vector& ydd_expected) noexcept override;

 private:
  std::unique_ptr<JointController> controller_;
};

/// Task space: y = x = f(q), the planar end-effector, and OptimalTorqueController (seed C)
/// tracks x_ri. The coupled reference's ẍ_ri = ẍ_base − S ⊙ ẍ_i is handed over as
/// TaskReference{x_r, ẋ_r, ẍ_base, S}, so the controller resolves the algebraic loop in ẍ_i just
/// as the joint-space controllers do in q̈_i. Works for any n ≥ 2 (SCARA: no null space).
class TaskSpaceTracker final : public CoupledTracker {
 public:
  /// Throws std::invalid_argument on a null controller.
  explicit TaskSpaceTracker(std::unique_ptr<OptimalTorqueController> controller);
  [[nodiscard]] CouplingSpace space() const noexcept override { return CouplingSpace::Task; }
  [[nodiscard]] int dof() const noexcept override { return controller_->dof(); }
  [[nodiscard]] int dim() const noexcept override { return 2; }
  [[nodiscard]] std::string describe() const override { return controller_->describe(); }
  void coordinates(const Vector& q, const Vector& qd, Vector& y, Vector& yd) noexcept override;
  ControlStatus update(const ControlInput& in, Vector& u, Vector& qdd_expected, Vector& ydd_expected) noexcept override;
  /// The controller's diagnostics of the last update() (K_s, saturation, σ of Γ, …).
  [[nodiscard]] const OptimalTorqueDiagnostics& diagnostics() const noexcept { return diag_; }

 private:
  std::unique_ptr<OptimalTorqueController> controller_;
  OptimalTorqueDiagnostics diag_;
  plants::TaskJacobian J_;
};

}  // namespace robosync::control
