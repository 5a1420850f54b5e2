#include "format.hpp"
#include "robosync/control/pd_plus.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace robosync::control {
namespace {

int checked_dof(const std::unique_ptr<plants::RigidBodyModel>& model) {
  if (!model) throw std::invalid_argument("PdPlusController: the model must not be null");
  return model->dof();
}

void require_positive(const Vector& gain, int dof, const char* name) {
  if (gain.size() != dof) {
    std::ostringstream os;
    os << "PdPlusController: " << name << " has " << gain.size() << " entries, expected the model's dof = " << dof;
    throw std::invalid_argument(os.str());
  }
  for (Eigen::Index k = 0; k < gain.size(); ++k) {
    if (!(std::isfinite(gain[k]) && gain[k] > 0.0)) {
      std::ostringstream os;
      os << "PdPlusController: " << name << "[" << k << "] (joint " << k << ") = " << gain[k]
         << " must be finite and > 0 (a positive-definite diagonal gain, which the Lyapunov "
            "argument of seed A needs)";
      throw std::invalid_argument(os.str());
    }
  }
}

using detail::format_vector;

}  // namespace

PdPlusController::PdPlusController(std::unique_ptr<plants::RigidBodyModel> model, Vector kp, Vector kd,
                                   AccelerationSource source)
    : model_(std::move(model)),
      kp_(std::move(kp)),
      kd_(std::move(kd)),
      source_(source),
      ws_(checked_dof(model_)),
      s_(Vector::Zero(model_->dof())),
      sd_(Vector::Zero(model_->dof())),
      tmp_(Vector::Zero(model_->dof())),
      tau_(Vector::Zero(model_->dof())) {
  require_positive(kp_, model_->dof(), "kp");
  require_positive(kd_, model_->dof(), "kd");
}

int PdPlusController::dof() const noexcept { return model_->dof(); }

std::string PdPlusController::describe() const {
  std::ostringstream os;
  os << "PD+ on the coupled reference (seed A), acceleration "
     << (source_ == AccelerationSource::Implicit ? "implicit" : "previous") << ", kp " << format_vector(kp_)
     << ", kd " << format_vector(kd_) << ", model " << model_->describe();
  return os.str();
}

ControlStatus PdPlusController::update(const ControlInput& in, Vector& u, Vector& qdd_expected) noexcept {
  const bool inputs_ok = in.q != nullptr && in.qd != nullptr && in.reference != nullptr &&
                         (source_ == AccelerationSource::Implicit || in.qdd_measured != nullptr);
  if (!inputs_ok) {
    u.setZero();
    qdd_expected.setZero();
    return ControlStatus::NonFiniteOutput;
  }
  const Vector& q = *in.q;
  const Vector& qd = *in.qd;
  CoupledReference& ref = *in.reference;
  const Vector& B = model_->viscous_friction();

  model_->dynamics_terms(q, qd, ws_.M, ws_.C, ws_.g);
  s_ = q - ref.q;
  sd_ = qd - ref.qd;

  if (source_ == AccelerationSource::Implicit) {
    // M s̈ = −(C + B + K_d) ṡ − K_p s with s̈ = q̈ − q̈_r = (I + S) q̈ − qdd_base:
    //   q̈ = (I + S)⁻¹ [qdd_base + M⁻¹(−(C + B + K_d) ṡ − K_p s)].
    tmp_.setZero();
    plants::add_product(ws_.C, sd_, -1.0, tmp_);  // (−C) ṡ, as Eigen's GEMV sums it
    tmp_.array() -= (B.array() + kd_.array()) * sd_.array() + kp_.array() * s_.array();
    plants::solve_spd(ws_.M, tmp_, ws_);
    qdd_expected.array() = (ref.qdd_base.array() + tmp_.array()) / (1.0 + ref.own_accel_gain.array());
    ref.resolve_acceleration(qdd_expected);
  } else {
    ref.resolve_acceleration(*in.qdd_measured);
  }

  // τ = M q̈_r + C q̇_r + g + B q̇_r − K_d ṡ − K_p s   (seed A eq. 8 + friction compensation).
  tau_.setZero();
  plants::add_product(ws_.M, ref.qdd, 1.0, tau_);
  plants::add_product(ws_.C, ref.qd, 1.0, tau_);
  tau_ += ws_.g;
  tau_.array() += B.array() * ref.qd.array() - kd_.array() * sd_.array() - kp_.array() * s_.array();
  u.array() = tau_.array() / model_->input_gain().array();

  if (!u.allFinite()) {
    u.setZero();
    qdd_expected.setZero();
    return ControlStatus::NonFiniteOutput;
  }
  if (source_ == AccelerationSource::Previous) {
    plants::forward_dynamics(*model_, q, qd, u, qdd_expected, ws_);  // q̈ = M⁻¹(K u − C q̇ − g − B q̇)
    if (!qdd_expected.allFinite()) {
      u.setZero();
      qdd_expected.setZero();
      return ControlStatus::NonFiniteOutput;
    }
  }
  return ControlStatus::Ok;
}

}  // namespace robosync::control
