#include "robosync/agent/hardware.hpp"

#include <cmath>
#include <stdexcept>

namespace robosync::agent {

SimulatedHardware::SimulatedHardware(std::unique_ptr<plants::RigidBodyModel> model, plants::JointState initial, int substeps,
                                     double control_period_s)
    : plant_(std::move(model), std::move(initial), substeps), period_s_(control_period_s),
      u_(Vector::Zero(plant_.model().dof())) {
  if (!(control_period_s > 0.0)) throw std::invalid_argument("SimulatedHardware: the control period must be > 0");
}

void SimulatedHardware::activate(TimeNs) {
  active_ = true;
  last_read_ = 0;  // the first step's read measures the arm where it waited
}

void SimulatedHardware::deactivate(TimeNs) noexcept {
  active_ = false;
  u_.setZero();
}

void SimulatedHardware::read(TimeNs now, Measurement& m) noexcept {
  if (active_ && last_read_ != 0 && now > last_read_) {
    const double dt = transport::to_seconds(now - last_read_);
    const int pieces = std::max(1, static_cast<int>(std::ceil(dt / period_s_ - 1e-9)));
    for (int i = 0; i < pieces; ++i) plant_.advance(u_, dt / pieces);
  }
  last_read_ = now;
  const auto& s = plant_.state();
  m = Measurement{&s.q, &s.qd, &plant_.acceleration(), MeasurementStatus::Fresh};
}

void SimulatedHardware::write(TimeNs, const Vector& u) noexcept {
  if (active_) u_ = u;
}

MeasurementDelay::MeasurementDelay(int dof, double delay_s, double period_s) : delay_s_(delay_s) {
  if (!(delay_s >= 0.0) || !(period_s > 0.0)) throw std::invalid_argument("MeasurementDelay: delay >= 0 and period > 0");
  const double periods = delay_s / period_s;
  whole_ = static_cast<std::size_t>(std::floor(periods + 1e-9));
  fraction_ = std::max(0.0, periods - static_cast<double>(whole_));
  if (fraction_ < 1e-9) fraction_ = 0.0;
  const std::size_t n = whole_ + 2;
  q_hist_.assign(n, Vector::Zero(dof));
  qd_hist_.assign(n, Vector::Zero(dof));
  qdd_hist_.assign(n, Vector::Zero(dof));
  q_ = qd_ = qdd_ = Vector::Zero(dof);
}

void MeasurementDelay::push(const Vector& q, const Vector& qd, const Vector& qdd) noexcept {
  const std::size_t n = q_hist_.size();
  q_hist_[head_] = q;
  qd_hist_[head_] = qd;
  qdd_hist_[head_] = qdd;
  const std::size_t newest = head_;
  head_ = (head_ + 1) % n;
  size_ = std::min(size_ + 1, n);
  // k periods back from the newest, clamped to the oldest held (the initial state early on).
  auto back = [&](std::size_t k) { return (newest + n - std::min(k, size_ - 1)) % n; };
  const std::size_t a = back(whole_), b = back(whole_ + 1);
  const double w = fraction_;
  q_ = (1.0 - w) * q_hist_[a] + w * q_hist_[b];
  qd_ = (1.0 - w) * qd_hist_[a] + w * qd_hist_[b];
  qdd_ = (1.0 - w) * qdd_hist_[a] + w * qdd_hist_[b];
}

}  // namespace robosync::agent
