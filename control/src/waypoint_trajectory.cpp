#include "robosync/control/waypoint_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace robosync::control {
namespace {

[[noreturn]] void refuse(std::size_t i, const std::string& what) {
  throw std::invalid_argument("WaypointTrajectory: waypoint " + std::to_string(i) + ": " + what);
}

void require_finite(const Vector& v, std::size_t i, const char* name) {
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    if (!std::isfinite(v[k])) refuse(i, std::string(name) + "[" + std::to_string(k) + "] is not finite");
  }
}

}  // namespace

WaypointTrajectory::WaypointTrajectory(std::vector<Waypoint> w) {
  if (w.empty()) throw std::invalid_argument("WaypointTrajectory: no waypoints");
  dim_ = w.front().pos.size();
  if (dim_ < 1) refuse(0, "pos is empty");
  if (w.front().t != 0.0) refuse(0, "the first waypoint is the start: t must be 0");
  for (std::size_t i = 0; i < w.size(); ++i) {
    const auto& p = w[i];
    if (!std::isfinite(p.t)) refuse(i, "t is not finite");
    if (i > 0 && !(p.t > w[i - 1].t)) refuse(i, "t must be later than the previous waypoint's");
    if (p.pos.size() != dim_) refuse(i, "pos has " + std::to_string(p.pos.size()) + " entries, expected " + std::to_string(dim_));
    if (p.vel.size() != 0 && p.vel.size() != dim_) refuse(i, "vel has " + std::to_string(p.vel.size()) + " entries, expected 0 or " + std::to_string(dim_));
    if (p.acc.size() != 0 && p.acc.size() != dim_) refuse(i, "acc has " + std::to_string(p.acc.size()) + " entries, expected 0 or " + std::to_string(dim_));
    require_finite(p.pos, i, "pos");
    require_finite(p.vel, i, "vel");
    require_finite(p.acc, i, "acc");
    times_.push_back(p.t);
  }
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    const auto& a = w[i];
    const auto& b = w[i + 1];
    const double T = b.t - a.t;
    Eigen::Matrix<double, Eigen::Dynamic, 6> c = Eigen::Matrix<double, Eigen::Dynamic, 6>::Zero(dim_, 6);
    const bool vel = a.vel.size() > 0 && b.vel.size() > 0;
    const bool acc = vel && a.acc.size() > 0 && b.acc.size() > 0;
    const Vector dp = b.pos - a.pos;
    c.col(0) = a.pos;
    if (acc) {
      // Quintic Hermite: r, ṙ, r̈ given at both ends.
      const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
      c.col(1) = a.vel;
      c.col(2) = a.acc / 2.0;
      c.col(3) = (20.0 * dp - (8.0 * b.vel + 12.0 * a.vel) * T - (3.0 * a.acc - b.acc) * T2) / (2.0 * T3);
      c.col(4) = (-30.0 * dp + (14.0 * b.vel + 16.0 * a.vel) * T + (3.0 * a.acc - 2.0 * b.acc) * T2) / (2.0 * T4);
      c.col(5) = (12.0 * dp - 6.0 * (b.vel + a.vel) * T - (a.acc - b.acc) * T2) / (2.0 * T5);
      orders_.push_back(5);
    } else if (vel) {
      // Cubic Hermite: r, ṙ given at both ends.
      c.col(1) = a.vel;
      c.col(2) = (3.0 * dp - (2.0 * a.vel + b.vel) * T) / (T * T);
      c.col(3) = (-2.0 * dp + (a.vel + b.vel) * T) / (T * T * T);
      orders_.push_back(3);
    } else {
      c.col(1) = dp / T;
      orders_.push_back(1);
    }
    coeffs_.push_back(std::move(c));
  }
  hold_start_ = w.front().pos;
  hold_end_ = w.back().pos;
}

void WaypointTrajectory::evaluate(double t, TrajectorySample& out) const noexcept {
  if (coeffs_.empty() || t <= 0.0 || t >= times_.back()) {
    out.pos = (coeffs_.empty() || t >= times_.back()) ? hold_end_ : hold_start_;
    out.vel.setZero();
    out.acc.setZero();
    return;
  }
  // The segment whose start is the last waypoint time <= t.
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const auto i = static_cast<std::size_t>(it - times_.begin()) - 1;
  const double s = t - times_[i];
  const auto& c = coeffs_[i];
  for (Eigen::Index k = 0; k < dim_; ++k) {
    // Horner on r = Σ c_j s^j and its two derivatives.
    out.pos[k] = c(k, 0) + s * (c(k, 1) + s * (c(k, 2) + s * (c(k, 3) + s * (c(k, 4) + s * c(k, 5)))));
    out.vel[k] = c(k, 1) + s * (2.0 * c(k, 2) + s * (3.0 * c(k, 3) + s * (4.0 * c(k, 4) + s * 5.0 * c(k, 5))));
    out.acc[k] = 2.0 * c(k, 2) + s * (6.0 * c(k, 3) + s * (12.0 * c(k, 4) + s * 20.0 * c(k, 5)));
  }
}

std::string WaypointTrajectory::describe() const {
  std::ostringstream os;
  os << "waypoints: " << times_.size() << " over " << times_.back() << " s";
  return os.str();
}

std::unique_ptr<Trajectory> WaypointTrajectory::clone() const { return std::make_unique<WaypointTrajectory>(*this); }

}  // namespace robosync::control
