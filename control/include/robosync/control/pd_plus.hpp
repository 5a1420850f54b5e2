#pragma once

#include <memory>

#include "robosync/control/controller.hpp"
#include "robosync/plants/rigid_body_model.hpp"

namespace robosync::control {

/// How q̈_i inside q̈_ri = q̈_d − Σ K_ij (q̈_i − q̈_j) is obtained (the algebraic loop of seed A).
enum class AccelerationSource {
  /// Solve the loop with the controller's model: substituting the control law into the model
  /// gives (I + S) q̈_i = qdd_base + M⁻¹(−(C + B + K_d) ṡ − K_p s), S = Σ_j K_ij (diagonal), so
  /// q̈_i has a closed form. Exact for an exact model; no one-step lag. The default.
  Implicit,
  /// Use the last measured acceleration. Introduces the discrete recursion
  /// q̈_i[k] ≈ −S q̈_i[k−1] + …, which is stable only while every diagonal entry of S is < 1.
  /// Sampled at dt the limit is S < (2 − δ)/(2 + δ), δ = dt λ_max(M⁻¹(B + K_d)); in a swarm whose
  /// peers' q̈ are one step old it applies to λ_max of the coupling Laplacian (docs/control.md §3).
  Previous,
};

/// PD+ on the coupled reference (seed A, eq. 8), with the model's viscous friction compensated
/// along the reference velocity:
///
///   τ_i = M(q_i) q̈_ri + C(q_i, q̇_i) q̇_ri + g(q_i) + B q̇_ri − K_d ṡ_i − K_p s_i,   u = K⁻¹ τ
///
/// with s_i = q_i − q_ri. Closed loop with an exact model: M s̈ + (C + B + K_d) ṡ + K_p s = 0.
class PdPlusController final : public JointController {
 public:
  /// Throws std::invalid_argument (naming the gain, the joint and the rule) unless kp and kd have
  /// model->dof() entries, all finite and > 0.
  PdPlusController(std::unique_ptr<plants::RigidBodyModel> model, Vector kp, Vector kd,
                   AccelerationSource source = AccelerationSource::Implicit);

  [[nodiscard]] int dof() const noexcept override;
  [[nodiscard]] std::string describe() const override;
  /// Returns NonFiniteOutput, with u and qdd_expected zeroed, when u is not finite or a needed
  /// input pointer (q, qd, reference; qdd_measured in Previous mode) is null.
  ControlStatus update(const ControlInput& in, Vector& u, Vector& qdd_expected) noexcept override;

  [[nodiscard]] AccelerationSource acceleration_source() const noexcept { return source_; }

 private:
  std::unique_ptr<plants::RigidBodyModel> model_;
  Vector kp_, kd_;
  AccelerationSource source_;
  plants::DynamicsWorkspace ws_;
  Vector s_, sd_, tmp_, tau_;
};

}  // namespace robosync::control
