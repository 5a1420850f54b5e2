#pragma once

#include <vector>

#include "robosync/plants/rigid_body_model.hpp"

namespace robosync::plants {

/// One link of a planar serial chain with revolute joints.
struct PlanarLink {
  double length = 1.0;    ///< joint-to-joint length l_i [m]
  double mass = 1.0;      ///< m_i [kg]
  double com = 0.5;       ///< distance of the centre of mass from the joint, lc_i [m], in [0, l_i]
  double inertia = 0.0;   ///< moment of inertia about the centre of mass, I_i [kg m²]
  double friction = 0.0;  ///< viscous friction at the joint, B_i [N m s/rad]
  double armature = 0.0;  ///< reflected rotor inertia added to M_ii, J_m [kg m²]
  double input_gain = 1.0;  ///< actuator gain k_i: joint torque = k_i u_i

  /// A uniform rod: lc = l/2, I = m l²/12.
  static PlanarLink uniform_rod(double length, double mass);
};

enum class Plane {
  Horizontal,  ///< no gravity in the plane of motion
  Vertical,    ///< gravity −g0 along the base y axis
};

/// A generic n-link planar arm. Joint i rotates link i relative to link i−1; the absolute angle
/// of link i is φ_i = q_1 + … + q_i. Kinematic and dynamic terms are closed-form sums over the
/// chain (the positions of the centres of mass and their Jacobians), so M, ∂M/∂q and hence the
/// Christoffel C are exact.
class PlanarArm final : public RigidBodyModel {
 public:
  /// Throws std::invalid_argument naming the link and the valid range on bad parameters.
  PlanarArm(std::vector<PlanarLink> links, Plane plane, double gravity_acceleration = 9.81);

  [[nodiscard]] int dof() const noexcept override { return static_cast<int>(links_.size()); }
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] const std::vector<PlanarLink>& links() const noexcept { return links_; }
  [[nodiscard]] Plane plane() const noexcept { return plane_; }

  void mass_matrix(const Vector& q, Matrix& M) const noexcept override;
  void coriolis_matrix(const Vector& q, const Vector& qd, Matrix& C) const noexcept override;
  void gravity(const Vector& q, Vector& g) const noexcept override;
  void dynamics_terms(const Vector& q, const Vector& qd, Matrix& M, Matrix& C, Vector& g) const noexcept override;
  void forward_dynamics(const Vector& q, const Vector& qd, const Vector& u, Vector& qdd,
                        DynamicsWorkspace& ws) const noexcept override;
  [[nodiscard]] const Vector& viscous_friction() const noexcept override { return friction_; }
  [[nodiscard]] const Vector& input_gain() const noexcept override { return input_gain_; }
  [[nodiscard]] double potential_energy(const Vector& q) const noexcept override;
  [[nodiscard]] Vector2 end_effector(const Vector& q) const noexcept override;
  void jacobian(const Vector& q, TaskJacobian& J) const noexcept override;
  [[nodiscard]] Vector2 jacobian_dot_times_qd(const Vector& q, const Vector& qd) const noexcept override;
  [[nodiscard]] std::unique_ptr<RigidBodyModel> clone() const override;

 private:
  /// Sines and cosines of the absolute angles φ_s into the scratch; reused while q is unchanged
  /// (a dynamics evaluation asks for M, C and g at the same q).
  void absolute_angles(const Vector& q) const noexcept;
  struct Kernels;  // planar_arm.cpp: each kernel once, for a compile-time size (n ≤ 3) and a dynamic one

  std::vector<PlanarLink> links_;
  Plane plane_;
  double g0_;
  Vector friction_;
  Vector input_gain_;
  // Constants precomputed from the links (see planar_arm.cpp for the derivation):
  Matrix coupling_;   ///< A_st = Σ_{i ≥ max(s,t)} m_i r_is r_it, symmetric
  Vector inertia_;    ///< I_s about the centre of mass
  Vector armature_;   ///< J_m,s (joint coordinates)
  Vector length_;     ///< l_s
  Vector moment_;     ///< a_s = m_s lc_s + l_s Σ_{i>s} m_i (first mass moment of the chain beyond joint s)
  // Scratch, sized once (see RigidBodyModel: one model per thread).
  mutable Vector cos_phi_;
  mutable Vector sin_phi_;
  mutable Vector phid_;
  mutable Vector angles_of_;  ///< the q that cos_phi_/sin_phi_ belong to
  mutable bool angles_valid_ = false;
};

/// The 2-DOF SCARA of seed B, Table 1: m = 10, 7 kg; l = 0.25, 0.18 m; uniform links
/// (m l²/3 = 0.208, 0.076 kg m² about the joint); rotor J_m = ½ M_r R² with M_r = 0.5, 0.3 kg and
/// R = 0.02, 0.01 m; B = 8.83, 2.77; k = 5, 2. Horizontal plane.
[[nodiscard]] PlanarArm make_seed_b_scara();

/// The 3-DOF horizontal redundant arm used for seed C (the seed gives no parameters):
/// l = 0.30, 0.25, 0.15 m; m = 4.0, 2.5, 1.0 kg; uniform links. Reach 0.70 m, so the seed's line
/// x = 0.4, y ∈ [−0.3, 0.3] (distance 0.4–0.5 m from the base) lies well inside the workspace.
[[nodiscard]] PlanarArm make_seed_c_redundant_arm();

}  // namespace robosync::plants
