// Fixed-step classical RK4 on (q, q̇) with a zero-order-hold input.

#include "robosync/plants/simulator.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace robosync::plants {

namespace {

int dof_of(const std::unique_ptr<RigidBodyModel>& model) {
  if (!model) throw std::invalid_argument("PlantSimulator: model is null");
  return model->dof();
}

void check_state(const JointState& s, int n) {
  if (s.q.size() != n || s.qd.size() != n) {
    throw std::invalid_argument("PlantSimulator: state has q of size " + std::to_string(s.q.size()) +
                                " and qd of size " + std::to_string(s.qd.size()) + " (the model has " +
                                std::to_string(n) + " degrees of freedom)");
  }
  if (!s.q.allFinite() || !s.qd.allFinite()) {
    throw std::invalid_argument("PlantSimulator: state is not finite (q and qd must be finite)");
  }
}

}  // namespace

PlantSimulator::PlantSimulator(std::unique_ptr<RigidBodyModel> model, JointState initial, int substeps)
    : model_(std::move(model)), state_(std::move(initial)), substeps_(substeps), ws_(dof_of(model_)) {
  const int n = model_->dof();
  check_state(state_, n);
  if (substeps_ < 1) {
    throw std::invalid_argument("PlantSimulator: substeps = " + std::to_string(substeps_) +
                                " is invalid (must be >= 1)");
  }
  qdd_.setZero(n);
  last_u_.setZero(n);
  for (Vector* v : {&k1q_, &k1v_, &k2q_, &k2v_, &k3q_, &k3v_, &k4q_, &k4v_, &tq_, &tv_}) v->setZero(n);
  derivative(state_.q, state_.qd, last_u_, qdd_);
}

void PlantSimulator::set_state(const JointState& s) {
  check_state(s, model_->dof());
  state_.q = s.q;
  state_.qd = s.qd;
  derivative(state_.q, state_.qd, last_u_, qdd_);
}

void PlantSimulator::derivative(const Vector& q, const Vector& qd, const Vector& u, Vector& qdd) noexcept {
  forward_dynamics(*model_, q, qd, u, qdd, ws_);
}

void PlantSimulator::advance(const Vector& u, double dt) noexcept {
  last_u_ = u;
  switch (state_.q.size()) {
    case 1: return rk4<1>(dt);
    case 2: return rk4<2>(dt);
    case 3: return rk4<3>(dt);
    default: return rk4<Eigen::Dynamic>(dt);
  }
}

// The stage arithmetic on views of the preallocated vectors, at a compile-time size up to three
// joints (the same element-wise operations, so the same bits, without the dynamic-size loops).
template <int N>
void PlantSimulator::rk4(double dt) noexcept {
  using View = Eigen::Map<Eigen::Matrix<double, N, 1>>;
  const Eigen::Index n = state_.q.size();
  auto view = [n](Vector& x) { return View(x.data(), n); };
  const double h = dt / static_cast<double>(substeps_);
  const double half = 0.5 * h;
  View q = view(state_.q);
  View v = view(state_.qd);
  View k1q = view(k1q_), k1v = view(k1v_), k2q = view(k2q_), k2v = view(k2v_), k3q = view(k3q_), k3v = view(k3v_),
       k4q = view(k4q_), k4v = view(k4v_), tq = view(tq_), tv = view(tv_);
  for (int i = 0; i < substeps_; ++i) {
    k1q = v;
    derivative(state_.q, state_.qd, last_u_, k1v_);

    tq = q + half * k1q;
    tv = v + half * k1v;
    k2q = tv;
    derivative(tq_, tv_, last_u_, k2v_);

    tq = q + half * k2q;
    tv = v + half * k2v;
    k3q = tv;
    derivative(tq_, tv_, last_u_, k3v_);

    tq = q + h * k3q;
    tv = v + h * k3v;
    k4q = tv;
    derivative(tq_, tv_, last_u_, k4v_);

    q += (h / 6.0) * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
    v += (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  derivative(state_.q, state_.qd, last_u_, qdd_);
}

double PlantSimulator::energy() noexcept {
  return kinetic_energy(*model_, state_.q, state_.qd, ws_) + model_->potential_energy(state_.q);
}

}  // namespace robosync::plants
