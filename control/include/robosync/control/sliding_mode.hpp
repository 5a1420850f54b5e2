#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "robosync/control/controller.hpp"
#include "robosync/plants/rigid_body_model.hpp"

namespace robosync::control {

using Vector2 = Eigen::Vector2d;

/// What the terms ψ_θ̇d θ̇_d and ψ_θ̈d θ̈_d of law (6) switch on. The seed states their purpose (to
/// remove the departure from the existence condition (7) that θ̇_d and θ̈_d cause during trajectory
/// control) but its printed switching signal, sgn(s ė) and sgn(s ë), does not follow from (7);
/// docs/scara-sliding-mode.md §2 derives the other two.
enum class FeedForwardSwitch {
  ErrorRate,  ///< ψ_θ̇d = β sgn(s ė), ψ_θ̈d = γ sgn(s ë): (6) as printed; β, γ any sign
  Reference,  ///< ψ_θ̇d = β sgn(s θ̇_d), ψ_θ̈d = γ sgn(s θ̈_d): what (7) needs; β, γ ≤ 0 (|β| ≥ B/k, |γ| ≥ J/k)
  Constant,   ///< ψ_θ̇d = β, ψ_θ̈d = γ, unswitched: the model feed-forward (B θ̇_d + J θ̈_d)/k; β, γ ≥ 0
};

/// Parameters of seed B's sliding-mode controller (Jin, Lee & Lee), per link (index 0 = link 1).
/// Defaults are the seed's values (Tables 1 and 3, text); where the seed leaves a choice open the
/// default is the interpretation argued in docs/scara-sliding-mode.md. Gains follow the seed's
/// sign convention: e = θ − θ_d, so a negative gain on e is restoring.
struct SlidingModeOptions {
  // Switching line s = c e + ė (5).
  Vector2 c{5.5, 5.5};
  // Law (6): u = ψ_d e + ψ_f + ψ_θ̇d θ̇_d + ψ_θ̈d θ̈_d.
  Vector2 alpha{-9.5, -6.0};  ///< α: ψ_d = ±α by sign(s e); Table 3's ψ_n
  Vector2 beta{0.0, 0.0};     ///< β: ψ_θ̇d = ±β by feed_forward_switch; not in Table 3 (docs)
  Vector2 gamma{0.0, 0.0};    ///< γ: ψ_θ̈d = ±γ by feed_forward_switch; not in Table 3 (docs)
  /// The signal β and γ switch on. The default is (6) as printed, so β, γ of existing swarm files
  /// keep their meaning.
  FeedForwardSwitch feed_forward_switch = FeedForwardSwitch::ErrorRate;
  Vector2 m1_toward{-2.5, -0.6};  ///< M1s, used when s e < 0; Table 3's M12
  Vector2 m1_away{-3.5, -1.5};    ///< M1u, used when s e ≥ 0; Table 3's M11
  Vector2 m21{-0.2, -0.2};        ///< M21 (ψ_f = ±(M11 + M21 |e|) by sign(s)); Table 3's M2
  // Table 3's Kp, Kv, Ki read as a PID term added to (6): u += Kp e + Kv ė + Ki ∫e dt (docs).
  Vector2 kp{-1.0, -1.0};
  Vector2 kv{-1.5, -1.5};
  Vector2 ki{-0.01, -0.01};
  // Dead-band (8): inside D = |s| / sqrt(c² + 1) < DBW the gain M11 becomes M_d.
  Vector2 dead_band_width{0.0, 0.0};  ///< DBW; 0 disables the dead-band
  Vector2 dead_band_gain{-0.5, -0.5};  ///< M_d
  // Hierarchy: link 1 has priority; link 2 gets u_2 = −K_h e_2 until |s_1| < ε.
  double epsilon = 0.05;              ///< ε on |s_1| [rad/s]; not given by the seed (docs)
  double hierarchy_kp = 5.5;          ///< K_h, the seed's "Kp = 5.5" of the lower layer
  bool latch_handover = true;         ///< once handed over, link 2 stays in sliding mode
  // The per-joint model (3) J θ̈ + B θ̇ + F = k u the controller knows (Table 1): never inside the
  // law; only for the acceleration it publishes (F taken as 0) when it is not given the arm's
  // model (a controller on its own; a swarm's agents always get the model).
  Vector2 inertia{0.208, 0.076};
  Vector2 friction{8.83, 2.77};
  Vector2 input_gain{5.0, 2.0};
};

/// Which branch of (6) each link used, and why (for tests, the experiment and its phase portraits).
struct SlidingModeJointState {
  double e = 0.0, ed = 0.0, edd = 0.0;  ///< errors (4) against the reference
  double s = 0.0;                        ///< s = c e + ė (5)
  double distance = 0.0;                 ///< D (8)
  bool in_dead_band = false;             ///< D < DBW: M11 replaced by M_d
  bool sliding = false;                  ///< false: link 2's proportional phase of the hierarchy
  double u = 0.0;
};

/// Seed B's hierarchical sliding-mode controller with a dead-band for a 2-DOF arm. Each joint i
/// sees only the simplified model (3): the coupling, Coriolis and centrifugal terms are the
/// disturbance F_i, and the law (6) is
///
///   u_i = ψ_d e_i + ψ_f + ψ_θ̇d θ̇_d + ψ_θ̈d θ̈_d        (+ the PID term of Table 3, see options)
///   ψ_d   = α sgn(s e),  ψ_θ̇d = β sgn(s ė),  ψ_θ̈d = γ sgn(s ë)   (see FeedForwardSwitch)
///   ψ_f   = sgn(s) (M11 + M21 |e|),   M11 = M1s if s e < 0, M1u otherwise, M_d if D < DBW
///
/// with sgn(0) = 0 (exactly on a switching surface a term that switches on it contributes
/// nothing). The reference is the agent's coupled reference: θ_d = q_r, θ̇_d = q̇_r, θ̈_d = q̈_r.
/// q̈_r depends on the arm's own q̈, which the controller cannot predict without the full model,
/// so it is resolved with the measured acceleration (the one the plant had under the last
/// input; AccelerationSource::Previous of PD+), and ë uses the same measurement. The output u is
/// the servo input; the plant applies τ = k u.
///
/// The acceleration it reports (`qdd_expected`, what the agent publishes as q̈_i and a PD+ peer
/// feeds into its M q̈_r) is the arm's: the forward dynamics of the arm's model under u, as PD+
/// and the optimal-torque controller report theirs. Model (3) with F = 0 would be 3.5-5× off
/// on link 1 (J₁ = 0.208 against the arm's H11 of 0.72-1.04) and jump by ~170 rad/s² at every
/// switch of u. The model is never used in the law: the controller stays seed B's.
///
/// Hierarchy: until |s_1| < ε, link 2 gets u_2 = −K_h e_2; from then on (6). With
/// `latch_handover` the hand-over is permanent; without it link 2 falls back to proportional
/// control whenever |s_1| ≥ ε again.
class SlidingModeController final : public JointController {
 public:
  /// Throws std::invalid_argument naming the parameter, link and valid range when an option is
  /// out of range (see the .cpp for each rule).
  /// `arm`: the arm's model, for the acceleration the controller reports (must have 2 joints);
  /// without it the report is model (3)'s (F = 0), the best the law's own model can say.
  explicit SlidingModeController(SlidingModeOptions options = {}, std::unique_ptr<plants::RigidBodyModel> arm = nullptr);

  [[nodiscard]] int dof() const noexcept override { return 2; }
  [[nodiscard]] std::string describe() const override;
  /// Returns NonFiniteOutput with u and qdd_expected zeroed when q, qd, qdd_measured or the
  /// reference is null, a vector is not of size 2, or u is not finite. qdd_expected is the arm's
  /// acceleration under u (see the class comment).
  ControlStatus update(const ControlInput& in, Vector& u, Vector& qdd_expected) noexcept override;
  void reset() noexcept override;

  [[nodiscard]] const SlidingModeOptions& options() const noexcept { return options_; }
  /// Changes the dead-band width of both links (the experiment sweeps it). Same rule as the
  /// constructor.
  void set_dead_band_width(const Vector2& width);
  [[nodiscard]] bool handed_over() const noexcept { return handed_over_; }
  [[nodiscard]] const SlidingModeJointState& joint_state(int link) const noexcept {
    return joints_[link == 0 ? 0 : 1];
  }

  /// Law (6) with the dead-band for one link, without the PID term and the hierarchy: a pure
  /// function of the errors, so each sign case can be checked.
  [[nodiscard]] static double switching_law(const SlidingModeOptions& o, int link, double e, double ed, double edd,
                                            double thd_d, double thdd_d) noexcept;
  /// D = |c e + ė| / sqrt(c² + 1), the distance of (e, ė) from the switching line (8).
  [[nodiscard]] static double distance_to_line(double c, double e, double ed) noexcept;

 private:
  SlidingModeOptions options_;
  std::unique_ptr<plants::RigidBodyModel> arm_;
  plants::DynamicsWorkspace ws_{2};
  bool handed_over_ = false;
  Vector2 integral_{0.0, 0.0};
  double last_t_ = 0.0;
  bool has_last_t_ = false;
  SlidingModeJointState joints_[2];
};

/// Throws std::invalid_argument naming the first option out of range.
void validate(const SlidingModeOptions& options);

/// "error_rate", "reference", "constant".
[[nodiscard]] const char* to_string(FeedForwardSwitch s) noexcept;

}  // namespace robosync::control
