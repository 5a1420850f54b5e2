#include "robosync/control/sliding_mode.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace robosync::control {
namespace {

double sgn(double x) noexcept { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

enum class Rule {
  Finite,
  Positive,     ///< > 0
  NonNegative,  ///< ≥ 0
  NonPositive,  ///< ≤ 0: restoring in the seed's convention e = θ − θ_d
};

const char* range_text(Rule rule) {
  switch (rule) {
    case Rule::Finite: return "finite";
    case Rule::Positive: return "finite and > 0";
    case Rule::NonNegative: return "finite and >= 0";
    case Rule::NonPositive: return "finite and <= 0";
  }
  return "";
}

bool satisfies(double v, Rule rule) {
  if (!std::isfinite(v)) return false;
  switch (rule) {
    case Rule::Finite: return true;
    case Rule::Positive: return v > 0.0;
    case Rule::NonNegative: return v >= 0.0;
    case Rule::NonPositive: return v <= 0.0;
  }
  return false;
}

void require(double v, Rule rule, const std::string& name, const char* why) {
  if (satisfies(v, rule)) return;
  std::ostringstream os;
  os << "SlidingModeController: " << name << " = " << v << " must be " << range_text(rule);
  if (why[0] != '\0') os << " (" << why << ")";
  throw std::invalid_argument(os.str());
}

void require(const Vector2& v, Rule rule, const char* name, const char* why = "") {
  for (int i = 0; i < 2; ++i) require(v[i], rule, std::string(name) + "[" + std::to_string(i) + "] (link " + std::to_string(i + 1) + ")", why);
}

}  // namespace

void validate(const SlidingModeOptions& o) {
  constexpr const char* restoring = "seed B's sign convention, e = theta - theta_d: a positive gain would push the state away from the line";
  require(o.c, Rule::Positive, "c", "the slope of the switching line s = c e + de; c > 0 makes the line attractive");
  require(o.alpha, Rule::NonPositive, "alpha", restoring);
  switch (o.feed_forward_switch) {
    case FeedForwardSwitch::ErrorRate:
      require(o.beta, Rule::Finite, "beta");
      require(o.gamma, Rule::Finite, "gamma");
      break;
    case FeedForwardSwitch::Reference: {
      // β sgn(s θ̇_d) θ̇_d puts k β |s θ̇_d| into s k u: only a negative β works against the −s B θ̇_d of (7).
      constexpr const char* why = "feed_forward_switch reference: beta sgn(s thd_d) must oppose the -s (B thd_d + J thdd_d) of (7)";
      require(o.beta, Rule::NonPositive, "beta", why);
      require(o.gamma, Rule::NonPositive, "gamma", why);
      break;
    }
    case FeedForwardSwitch::Constant: {
      constexpr const char* why = "feed_forward_switch constant: beta thd_d + gamma thdd_d supplies (B thd_d + J thdd_d)/k";
      require(o.beta, Rule::NonNegative, "beta", why);
      require(o.gamma, Rule::NonNegative, "gamma", why);
      break;
    }
  }
  require(o.m1_toward, Rule::NonPositive, "m1_toward (M1s)", restoring);
  require(o.m1_away, Rule::NonPositive, "m1_away (M1u)", restoring);
  require(o.m21, Rule::NonPositive, "m21", restoring);
  require(o.kp, Rule::NonPositive, "kp", restoring);
  require(o.kv, Rule::NonPositive, "kv", restoring);
  require(o.ki, Rule::NonPositive, "ki", restoring);
  require(o.dead_band_width, Rule::NonNegative, "dead_band_width", "0 disables the dead-band");
  require(o.dead_band_gain, Rule::NonPositive, "dead_band_gain (M_d)", restoring);
  require(o.epsilon, Rule::Positive, "epsilon", "the hand-over threshold on |s_1|");
  require(o.hierarchy_kp, Rule::NonNegative, "hierarchy_kp", "link 2's proportional gain before the hand-over, u_2 = -K_h e_2");
  require(o.inertia, Rule::Positive, "inertia", "J of model (3)");
  require(o.friction, Rule::NonNegative, "friction", "B of model (3)");
  require(o.input_gain, Rule::Positive, "input_gain", "k of model (3)");
}

const char* to_string(FeedForwardSwitch s) noexcept {
  switch (s) {
    case FeedForwardSwitch::ErrorRate: return "error_rate";
    case FeedForwardSwitch::Reference: return "reference";
    case FeedForwardSwitch::Constant: return "constant";
  }
  return "";
}

SlidingModeController::SlidingModeController(SlidingModeOptions options, std::unique_ptr<plants::RigidBodyModel> arm)
    : options_(options), arm_(std::move(arm)) {
  validate(options_);
  if (arm_ && arm_->dof() != 2) {
    throw std::invalid_argument("sliding mode: the arm's model has " + std::to_string(arm_->dof()) +
                                " joints (seed B's controller is for 2)");
  }
}

std::string SlidingModeController::describe() const {
  const auto& o = options_;
  std::ostringstream os;
  os << "sliding mode with dead-band (seed B): c [" << o.c[0] << ", " << o.c[1] << "], alpha [" << o.alpha[0] << ", "
     << o.alpha[1] << "], M1s [" << o.m1_toward[0] << ", " << o.m1_toward[1] << "], M1u [" << o.m1_away[0] << ", "
     << o.m1_away[1] << "], DBW [" << o.dead_band_width[0] << ", " << o.dead_band_width[1] << "], M_d ["
     << o.dead_band_gain[0] << ", " << o.dead_band_gain[1] << "], beta [" << o.beta[0] << ", " << o.beta[1] << "], gamma ["
     << o.gamma[0] << ", " << o.gamma[1] << "] switched by " << to_string(o.feed_forward_switch) << ", epsilon " << o.epsilon
     << (o.latch_handover ? " (latched)" : " (not latched)");
  return os.str();
}

void SlidingModeController::set_dead_band_width(const Vector2& width) {
  SlidingModeOptions o = options_;
  o.dead_band_width = width;
  validate(o);
  options_ = o;
}

void SlidingModeController::reset() noexcept {
  handed_over_ = false;
  integral_.setZero();
  has_last_t_ = false;
  last_t_ = 0.0;
  joints_[0] = joints_[1] = SlidingModeJointState{};
}

double SlidingModeController::distance_to_line(double c, double e, double ed) noexcept {
  return std::abs(c * e + ed) / std::sqrt(c * c + 1.0);
}

double SlidingModeController::switching_law(const SlidingModeOptions& o, int link, double e, double ed, double edd,
                                            double thd_d, double thdd_d) noexcept {
  const int i = link == 0 ? 0 : 1;
  const double s = o.c[i] * e + ed;
  const double psi_d = o.alpha[i] * sgn(s * e);
  double psi_thd = o.beta[i];
  double psi_thdd = o.gamma[i];
  switch (o.feed_forward_switch) {
    case FeedForwardSwitch::ErrorRate:
      psi_thd *= sgn(s * ed);
      psi_thdd *= sgn(s * edd);
      break;
    case FeedForwardSwitch::Reference:
      psi_thd *= sgn(s * thd_d);
      psi_thdd *= sgn(s * thdd_d);
      break;
    case FeedForwardSwitch::Constant: break;
  }
  // The seed's M1s for a state heading toward the line (s e < 0) and M1u on the side away from
  // the origin; at s e = 0 the larger gain is the safe one, and it is the default's M1u.
  double m11 = s * e < 0.0 ? o.m1_toward[i] : o.m1_away[i];
  if (distance_to_line(o.c[i], e, ed) < o.dead_band_width[i]) m11 = o.dead_band_gain[i];
  const double psi_f = sgn(s) * (m11 + o.m21[i] * std::abs(e));
  return psi_d * e + psi_f + psi_thd * thd_d + psi_thdd * thdd_d;
}

ControlStatus SlidingModeController::update(const ControlInput& in, Vector& u, Vector& qdd_expected) noexcept {
  const bool inputs_ok = in.q != nullptr && in.qd != nullptr && in.qdd_measured != nullptr && in.reference != nullptr &&
                         in.q->size() == 2 && in.qd->size() == 2 && in.qdd_measured->size() == 2 && u.size() == 2 &&
                         qdd_expected.size() == 2 && in.reference->q.size() == 2;
  if (!inputs_ok) {
    if (u.size() > 0) u.setZero();
    if (qdd_expected.size() > 0) qdd_expected.setZero();
    return ControlStatus::NonFiniteOutput;
  }
  const SlidingModeOptions& o = options_;
  const Vector& q = *in.q;
  const Vector& qd = *in.qd;
  const Vector& qdd = *in.qdd_measured;
  CoupledReference& ref = *in.reference;
  // Model (3) cannot predict the own q̈ that q̈_r needs: use the measured one (docs).
  ref.resolve_acceleration(qdd);

  const double dt = has_last_t_ ? in.t - last_t_ : 0.0;
  last_t_ = in.t;
  has_last_t_ = true;

  for (int i = 0; i < 2; ++i) {
    SlidingModeJointState& js = joints_[i];
    js.e = q[i] - ref.q[i];
    js.ed = qd[i] - ref.qd[i];
    js.edd = qdd[i] - ref.qdd[i];
    js.s = o.c[i] * js.e + js.ed;
    js.distance = distance_to_line(o.c[i], js.e, js.ed);
    js.in_dead_band = js.distance < o.dead_band_width[i];
    if (dt > 0.0) integral_[i] += js.e * dt;  // rectangle rule: the error held over the period
  }

  const bool link1_on_line = std::abs(joints_[0].s) < o.epsilon;
  handed_over_ = o.latch_handover ? (handed_over_ || link1_on_line) : link1_on_line;

  for (int i = 0; i < 2; ++i) {
    SlidingModeJointState& js = joints_[i];
    js.sliding = i == 0 || handed_over_;
    if (js.sliding) {
      js.u = switching_law(o, i, js.e, js.ed, js.edd, ref.qd[i], ref.qdd[i]) + o.kp[i] * js.e + o.kv[i] * js.ed +
             o.ki[i] * integral_[i];
    } else {
      js.u = -o.hierarchy_kp * js.e;
    }
    u[i] = js.u;
    if (!arm_) qdd_expected[i] = (o.input_gain[i] * js.u - o.friction[i] * qd[i]) / o.inertia[i];
  }
  if (arm_) plants::forward_dynamics(*arm_, q, qd, u, qdd_expected, ws_);

  if (!u.allFinite() || !qdd_expected.allFinite()) {
    u.setZero();
    qdd_expected.setZero();
    return ControlStatus::NonFiniteOutput;
  }
  return ControlStatus::Ok;
}

}  // namespace robosync::control
