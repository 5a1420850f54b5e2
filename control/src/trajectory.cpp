#include "format.hpp"
#include "robosync/control/trajectory.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace robosync::control {
namespace {

using detail::format_vector;

void require_finite(const Vector& v, const char* where, const char* name) {
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    if (!std::isfinite(v[k])) {
      std::ostringstream os;
      os << where << ": " << name << '[' << k << "] = " << v[k] << " must be finite";
      throw std::invalid_argument(os.str());
    }
  }
}

void require_same_size(const Vector& a, const Vector& b, const char* where, const char* name_a,
                       const char* name_b) {
  if (a.size() != b.size()) {
    std::ostringstream os;
    os << where << ": " << name_b << " has " << b.size() << " entries but " << name_a << " has "
       << a.size() << " (they must match)";
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

TrajectorySample Trajectory::make_sample() const {
  const auto n = static_cast<Eigen::Index>(dim());
  return TrajectorySample{Vector::Zero(n), Vector::Zero(n), Vector::Zero(n)};
}

// ---------------------------------------------------------------------------------------------
// Quintic

QuinticTrajectory::QuinticTrajectory(Vector start, Vector goal, double duration)
    : start_(std::move(start)), goal_(std::move(goal)), duration_(duration) {
  constexpr const char* where = "QuinticTrajectory";
  if (start_.size() < 1) throw std::invalid_argument("QuinticTrajectory: start must have at least 1 entry");
  require_same_size(start_, goal_, where, "start", "goal");
  require_finite(start_, where, "start");
  require_finite(goal_, where, "goal");
  if (!(std::isfinite(duration_) && duration_ > 0.0)) {
    std::ostringstream os;
    os << where << ": duration = " << duration_ << " s must be finite and > 0";
    throw std::invalid_argument(os.str());
  }
}

void QuinticTrajectory::evaluate(double t, TrajectorySample& out) const noexcept {
  // r = r0 + Δ σ(τ), σ = 10τ³ − 15τ⁴ + 6τ⁵, τ = t/T; ṙ = Δ σ'/T, r̈ = Δ σ''/T².
  if (t <= 0.0) {
    out.pos = start_;
    out.vel.setZero();
    out.acc.setZero();
    return;
  }
  if (t >= duration_) {
    out.pos = goal_;
    out.vel.setZero();
    out.acc.setZero();
    return;
  }
  const double tau = t / duration_;
  const double tau2 = tau * tau;
  const double tau3 = tau2 * tau;
  const double sigma = tau3 * (10.0 - 15.0 * tau + 6.0 * tau2);
  const double dsigma = 30.0 * tau2 * (1.0 - 2.0 * tau + tau2) / duration_;
  const double ddsigma = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * tau2) / (duration_ * duration_);
  out.pos = start_ + sigma * (goal_ - start_);
  out.vel = dsigma * (goal_ - start_);
  out.acc = ddsigma * (goal_ - start_);
}

std::string QuinticTrajectory::describe() const {
  std::ostringstream os;
  os << "quintic " << format_vector(start_) << " -> " << format_vector(goal_) << " in " << duration_ << " s";
  return os.str();
}

std::unique_ptr<Trajectory> QuinticTrajectory::clone() const { return std::make_unique<QuinticTrajectory>(*this); }

// ---------------------------------------------------------------------------------------------
// Sinusoid

SinusoidTrajectory::SinusoidTrajectory(Vector offset, Vector amplitude, Vector frequency_hz, Vector phase)
    : offset_(std::move(offset)), amplitude_(std::move(amplitude)), phase_(std::move(phase)) {
  constexpr const char* where = "SinusoidTrajectory";
  if (offset_.size() < 1) throw std::invalid_argument("SinusoidTrajectory: offset must have at least 1 entry");
  require_same_size(offset_, amplitude_, where, "offset", "amplitude");
  require_same_size(offset_, frequency_hz, where, "offset", "frequency_hz");
  require_same_size(offset_, phase_, where, "offset", "phase");
  require_finite(offset_, where, "offset");
  require_finite(amplitude_, where, "amplitude");
  require_finite(frequency_hz, where, "frequency_hz");
  require_finite(phase_, where, "phase");
  for (Eigen::Index k = 0; k < frequency_hz.size(); ++k) {
    if (frequency_hz[k] < 0.0) {
      std::ostringstream os;
      os << where << ": frequency_hz[" << k << "] = " << frequency_hz[k] << " must be >= 0";
      throw std::invalid_argument(os.str());
    }
  }
  omega_ = 2.0 * std::numbers::pi * frequency_hz;
}

double SinusoidTrajectory::duration() const noexcept { return std::numeric_limits<double>::infinity(); }

void SinusoidTrajectory::evaluate(double t, TrajectorySample& out) const noexcept {
  // For t < 0 the start r(0) is held (zero velocity and acceleration), as for every trajectory.
  const bool hold = t < 0.0;
  const double tt = hold ? 0.0 : t;
  for (Eigen::Index k = 0; k < offset_.size(); ++k) {
    const double arg = omega_[k] * tt + phase_[k];
    const double sn = std::sin(arg);
    out.pos[k] = offset_[k] + amplitude_[k] * sn;
    if (hold) {
      out.vel[k] = 0.0;
      out.acc[k] = 0.0;
    } else {
      out.vel[k] = amplitude_[k] * omega_[k] * std::cos(arg);
      out.acc[k] = -amplitude_[k] * omega_[k] * omega_[k] * sn;
    }
  }
}

std::string SinusoidTrajectory::describe() const {
  std::ostringstream os;
  os << "sinusoid offset " << format_vector(offset_) << " amplitude " << format_vector(amplitude_)
     << " frequency_hz " << format_vector(omega_ / (2.0 * std::numbers::pi)) << " phase " << format_vector(phase_);
  return os.str();
}

std::unique_ptr<Trajectory> SinusoidTrajectory::clone() const { return std::make_unique<SinusoidTrajectory>(*this); }

// ---------------------------------------------------------------------------------------------
// Trapezoidal line (seed C)

TrapezoidalLineTrajectory::TrapezoidalLineTrajectory(Vector2 start, Vector2 goal, double max_speed,
                                                     double accel_time)
    : start_(start), goal_(goal), max_speed_(max_speed), accel_time_(accel_time) {
  constexpr const char* where = "TrapezoidalLineTrajectory";
  if (!start_.allFinite() || !goal_.allFinite()) {
    std::ostringstream os;
    os << where << ": start (" << start_.x() << ", " << start_.y() << ") and goal (" << goal_.x() << ", "
       << goal_.y() << ") must be finite";
    throw std::invalid_argument(os.str());
  }
  if (!(std::isfinite(max_speed_) && max_speed_ > 0.0)) {
    std::ostringstream os;
    os << where << ": max_speed = " << max_speed_ << " m/s must be finite and > 0";
    throw std::invalid_argument(os.str());
  }
  if (!(std::isfinite(accel_time_) && accel_time_ > 0.0)) {
    std::ostringstream os;
    os << where << ": accel_time = " << accel_time_ << " s must be finite and > 0";
    throw std::invalid_argument(os.str());
  }
  const Vector2 delta = goal_ - start_;
  distance_ = delta.norm();
  direction_ = distance_ > 0.0 ? Vector2(delta / distance_) : Vector2::Zero();
  // Accelerating and decelerating over accel_time each at a = v/accel_time covers v·accel_time.
  if (distance_ >= max_speed_ * accel_time_) {
    peak_speed_ = max_speed_;
    cruise_time_ = (distance_ - max_speed_ * accel_time_) / max_speed_;
  } else {
    peak_speed_ = distance_ / accel_time_;  // triangular: same accel_time, lower peak
    cruise_time_ = 0.0;
  }
  duration_ = 2.0 * accel_time_ + cruise_time_;
}

void TrapezoidalLineTrajectory::evaluate(double t, TrajectorySample& out) const noexcept {
  // Arc length s(t), speed v(t), tangential acceleration a(t) along the line.
  const double a = peak_speed_ / accel_time_;
  const double t_dec = accel_time_ + cruise_time_;
  double s = 0.0;
  double v = 0.0;
  double acc = 0.0;
  if (t <= 0.0) {
    s = 0.0;
  } else if (t < accel_time_) {
    s = 0.5 * a * t * t;
    v = a * t;
    acc = a;
  } else if (t < t_dec) {
    s = 0.5 * peak_speed_ * accel_time_ + peak_speed_ * (t - accel_time_);
    v = peak_speed_;
  } else if (t < duration_) {
    const double r = duration_ - t;  // time left
    s = distance_ - 0.5 * a * r * r;
    v = a * r;
    acc = -a;
  } else {
    s = distance_;
  }
  if (t >= duration_) {
    out.pos = goal_;  // exact, no rounding from start + s·direction
  } else {
    out.pos = start_ + s * direction_;
  }
  out.vel = v * direction_;
  out.acc = acc * direction_;
}

std::string TrapezoidalLineTrajectory::describe() const {
  std::ostringstream os;
  os << "trapezoidal line (" << start_.x() << ", " << start_.y() << ") -> (" << goal_.x() << ", " << goal_.y()
     << "), max_speed " << max_speed_ << " m/s, accel_time " << accel_time_ << " s, peak " << peak_speed_
     << " m/s, duration " << duration_ << " s";
  return os.str();
}

std::unique_ptr<Trajectory> TrapezoidalLineTrajectory::clone() const {
  return std::make_unique<TrapezoidalLineTrajectory>(*this);
}

}  // namespace robosync::control
