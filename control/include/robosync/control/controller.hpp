#pragma once

#include <Eigen/Core>
#include <string>

#include "robosync/control/coupling.hpp"

namespace robosync::control {

/// What a local controller sees in one control step.
struct ControlInput {
  double t = 0.0;                                 ///< seconds since the run started
  const Vector* q = nullptr;                      ///< measured joint position
  const Vector* qd = nullptr;                     ///< measured joint velocity
  const Vector* qdd_measured = nullptr;           ///< last measured/estimated joint acceleration
  CoupledReference* reference = nullptr;          ///< the coupled reference to track (qdd resolved by update())
};

enum class ControlStatus {
  Ok,
  NonFiniteOutput,  ///< u would be NaN/Inf: the caller must not apply it
};

/// A joint-space tracking controller running inside an agent (ros2_control's update(): called
/// once per period, real-time safe, never allocates, never throws).
class JointController {
 public:
  virtual ~JointController() = default;
  [[nodiscard]] virtual int dof() const noexcept = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
  /// Computes the actuator command u (size dof, preallocated) and the joint acceleration the
  /// controller expects the arm to have under it (`qdd_expected`, what the agent publishes as
  /// q̈_i). Must resolve `reference->qdd`.
  virtual ControlStatus update(const ControlInput& in, Vector& u, Vector& qdd_expected) noexcept = 0;
  /// Forgets internal state (integrators, switching history) before a new run.
  virtual void reset() noexcept {}
};

}  // namespace robosync::control
