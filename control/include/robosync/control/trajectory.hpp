#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

namespace robosync::control {

using Vector = Eigen::VectorXd;
using Vector2 = Eigen::Vector2d;

/// Position, velocity and acceleration of a reference at one instant. Sized once by the
/// trajectory (`Trajectory::make_sample()`); evaluate() then never allocates.
struct TrajectorySample {
  Vector pos;
  Vector vel;
  Vector acc;
};

/// A reference signal r(t) with its first two derivatives, in joint space (dim = n) or task
/// space (dim = 2). Time t is measured from the trajectory's own start; for t < 0 the start
/// is held and past duration() the end is held (sinusoids have no end: duration() = +inf).
class Trajectory {
 public:
  virtual ~Trajectory() = default;
  [[nodiscard]] virtual int dim() const noexcept = 0;
  [[nodiscard]] virtual double duration() const noexcept = 0;
  virtual void evaluate(double t, TrajectorySample& out) const noexcept = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
  [[nodiscard]] virtual std::unique_ptr<Trajectory> clone() const = 0;

  [[nodiscard]] TrajectorySample make_sample() const;
};

/// Quintic point-to-point move from `start` to `goal` in `duration` seconds, zero velocity and
/// acceleration at both ends: r = start + (goal − start)(10τ³ − 15τ⁴ + 6τ⁵), τ = t / duration.
class QuinticTrajectory final : public Trajectory {
 public:
  /// Throws std::invalid_argument on mismatched sizes or duration ≤ 0.
  QuinticTrajectory(Vector start, Vector goal, double duration);
  [[nodiscard]] int dim() const noexcept override { return static_cast<int>(start_.size()); }
  [[nodiscard]] double duration() const noexcept override { return duration_; }
  void evaluate(double t, TrajectorySample& out) const noexcept override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] std::unique_ptr<Trajectory> clone() const override;

 private:
  Vector start_, goal_;
  double duration_;
};

/// r_k(t) = offset_k + amplitude_k sin(2π frequency_k t + phase_k), per coordinate.
class SinusoidTrajectory final : public Trajectory {
 public:
  /// Throws std::invalid_argument on mismatched sizes, negative frequency or non-finite values.
  SinusoidTrajectory(Vector offset, Vector amplitude, Vector frequency_hz, Vector phase);
  [[nodiscard]] int dim() const noexcept override { return static_cast<int>(offset_.size()); }
  [[nodiscard]] double duration() const noexcept override;
  void evaluate(double t, TrajectorySample& out) const noexcept override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] std::unique_ptr<Trajectory> clone() const override;

 private:
  Vector offset_, amplitude_, omega_, phase_;
};

/// Straight line in the task plane from `start` to `goal` with a trapezoidal speed profile
/// (seed C): constant acceleration for `accel_time` up to `max_speed`, cruise, symmetric
/// deceleration. When the line is too short to reach max_speed the profile is triangular with
/// the same accel_time (peak speed = distance / accel_time). dim() = 2.
class TrapezoidalLineTrajectory final : public Trajectory {
 public:
  /// Throws std::invalid_argument on max_speed ≤ 0, accel_time ≤ 0 or non-finite points.
  TrapezoidalLineTrajectory(Vector2 start, Vector2 goal, double max_speed, double accel_time);
  [[nodiscard]] int dim() const noexcept override { return 2; }
  [[nodiscard]] double duration() const noexcept override { return duration_; }
  void evaluate(double t, TrajectorySample& out) const noexcept override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] std::unique_ptr<Trajectory> clone() const override;
  [[nodiscard]] double peak_speed() const noexcept { return peak_speed_; }

 private:
  Vector2 start_, goal_, direction_;
  double distance_, max_speed_, accel_time_, peak_speed_, cruise_time_, duration_;
};

}  // namespace robosync::control
