#pragma once

#include <memory>

#include "robosync/plants/rigid_body_model.hpp"

namespace robosync::plants {

/// Joint-space state of one arm.
struct JointState {
  Vector q;
  Vector qd;
};

/// Simulates one arm with a fixed-step classical RK4 on (q, q̇), the input held constant
/// (zero-order hold) over each advance() call, which is split into `substeps` RK4 steps so the
/// control period and the integration step can differ.
class PlantSimulator {
 public:
  /// Throws std::invalid_argument when substeps < 1 or the state has the wrong size.
  PlantSimulator(std::unique_ptr<RigidBodyModel> model, JointState initial, int substeps = 1);

  /// Advances the state by dt under input u (held). No allocation.
  void advance(const Vector& u, double dt) noexcept;

  [[nodiscard]] const JointState& state() const noexcept { return state_; }
  void set_state(const JointState& s);
  /// q̈ at the current state under the input last applied (zero before the first advance()):
  /// what an accelerometer/differentiator would report at the sample instant.
  [[nodiscard]] const Vector& acceleration() const noexcept { return qdd_; }
  /// q̈ at the current state under input `u` (M⁻¹(K u − C q̇ − g − B q̇)): the acceleration the
  /// arm has from the instant `u` is applied, so a log row's q, q̇, q̈ and u belong together. No
  /// allocation (qdd preallocated to dof).
  void acceleration_under(const Vector& u, Vector& qdd) noexcept { derivative(state_.q, state_.qd, u, qdd); }
  [[nodiscard]] const RigidBodyModel& model() const noexcept { return *model_; }
  [[nodiscard]] int substeps() const noexcept { return substeps_; }
  /// Kinetic plus potential energy at the current state.
  [[nodiscard]] double energy() noexcept;

 private:
  void derivative(const Vector& q, const Vector& qd, const Vector& u, Vector& qdd) noexcept;
  template <int N>
  void rk4(double dt) noexcept;

  std::unique_ptr<RigidBodyModel> model_;
  JointState state_;
  int substeps_;
  DynamicsWorkspace ws_;
  Vector qdd_;
  Vector last_u_;
  // RK4 stages.
  Vector k1q_, k1v_, k2q_, k2v_, k3q_, k3v_, k4q_, k4v_, tq_, tv_;
};

}  // namespace robosync::plants
