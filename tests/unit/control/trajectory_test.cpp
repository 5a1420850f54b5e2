#include "robosync/control/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace robosync::control {
namespace {

using Factory = std::unique_ptr<Trajectory> (*)();

std::unique_ptr<Trajectory> make_quintic() {
  Vector a(3), b(3);
  a << 0.1, -0.4, 1.0;
  b << 1.2, 0.3, -0.5;
  return std::make_unique<QuinticTrajectory>(a, b, 1.7);
}

std::unique_ptr<Trajectory> make_sinusoid() {
  Vector off(2), amp(2), f(2), ph(2);
  off << 0.2, -0.1;
  amp << 0.5, 0.25;
  f << 0.5, 1.3;
  ph << 0.0, 0.7;
  return std::make_unique<SinusoidTrajectory>(off, amp, f, ph);
}

std::unique_ptr<Trajectory> make_seed_c_line() {
  return std::make_unique<TrapezoidalLineTrajectory>(Vector2(0.4, 0.3), Vector2(0.4, -0.3), 1.0, 0.1);
}

struct NamedFactory {
  const char* name;
  Factory make;
};

class EveryTrajectory : public ::testing::TestWithParam<NamedFactory> {};

TEST_P(EveryTrajectory, DerivativesMatchCentralDifferencesAtManyTimes) {
  // Arrange
  const auto sut = GetParam().make();
  auto lo = sut->make_sample();
  auto mid = sut->make_sample();
  auto hi = sut->make_sample();
  const double end = std::isfinite(sut->duration()) ? sut->duration() : 3.0;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> pick(0.0, end);
  const double h = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    const double t = pick(rng);
    // Skip the switching instants of the trapezoid (acceleration is discontinuous there).
    bool near_switch = false;
    if (const auto* line = dynamic_cast<const TrapezoidalLineTrajectory*>(sut.get())) {
      for (double ts : {0.0, 0.1, line->duration() - 0.1, line->duration()})
        near_switch = near_switch || std::abs(t - ts) < 10 * h;
    }
    if (near_switch || t < 10 * h || t > end - 10 * h) continue;
    // Act
    sut->evaluate(t - h, lo);
    sut->evaluate(t, mid);
    sut->evaluate(t + h, hi);
    // Assert
    const Vector vel_fd = (hi.pos - lo.pos) / (2 * h);
    const Vector acc_fd = (hi.vel - lo.vel) / (2 * h);
    EXPECT_LT((vel_fd - mid.vel).norm(), 1e-6 * (1.0 + mid.vel.norm())) << "t = " << t;
    EXPECT_LT((acc_fd - mid.acc).norm(), 1e-5 * (1.0 + mid.acc.norm())) << "t = " << t;
  }
}

TEST_P(EveryTrajectory, HoldsTheStartBeforeTimeZero) {
  const auto sut = GetParam().make();
  auto at_zero = sut->make_sample();
  auto before = sut->make_sample();
  sut->evaluate(0.0, at_zero);
  sut->evaluate(-2.5, before);
  EXPECT_TRUE(before.pos.isApprox(at_zero.pos, 1e-15));
  EXPECT_EQ(before.vel.norm(), 0.0);
  EXPECT_EQ(before.acc.norm(), 0.0);
}

TEST_P(EveryTrajectory, SampleHasTheTrajectoryDimension) {
  const auto sut = GetParam().make();
  const auto sample = sut->make_sample();
  EXPECT_EQ(sample.pos.size(), sut->dim());
  EXPECT_EQ(sample.vel.size(), sut->dim());
  EXPECT_EQ(sample.acc.size(), sut->dim());
}

TEST_P(EveryTrajectory, CloneEvaluatesTheSame) {
  const auto sut = GetParam().make();
  const auto copy = sut->clone();
  auto a = sut->make_sample();
  auto b = copy->make_sample();
  sut->evaluate(0.333, a);
  copy->evaluate(0.333, b);
  EXPECT_EQ(a.pos, b.pos);
  EXPECT_EQ(a.vel, b.vel);
  EXPECT_EQ(a.acc, b.acc);
  EXPECT_EQ(sut->describe(), copy->describe());
}

std::string trajectory_name(const ::testing::TestParamInfo<NamedFactory>& param_info) {
  return param_info.param.name;
}

INSTANTIATE_TEST_SUITE_P(Trajectories, EveryTrajectory,
                         ::testing::Values(NamedFactory{"Quintic", &make_quintic},
                                           NamedFactory{"Sinusoid", &make_sinusoid},
                                           NamedFactory{"TrapezoidalLine", &make_seed_c_line}),
                         trajectory_name);

TEST(QuinticTrajectory, MeetsItsBoundaryConditions) {
  const auto sut = make_quintic();
  auto s = sut->make_sample();
  Vector a(3), b(3);
  a << 0.1, -0.4, 1.0;
  b << 1.2, 0.3, -0.5;
  for (double t : {0.0, 1e-9}) {
    sut->evaluate(t, s);
    EXPECT_LT((s.pos - a).norm(), 1e-12);
    EXPECT_LT(s.vel.norm(), 1e-12);
    EXPECT_LT(s.acc.norm(), 1e-6);
  }
  for (double t : {1.7, 1.7 - 1e-9, 10.0}) {
    sut->evaluate(t, s);
    EXPECT_LT((s.pos - b).norm(), 1e-12);
    EXPECT_LT(s.vel.norm(), 1e-12);
    EXPECT_LT(s.acc.norm(), 1e-6);
  }
  sut->evaluate(0.85, s);  // symmetric: halfway at half time, peak speed 15/8 Δ/T
  EXPECT_LT((s.pos - 0.5 * (a + b)).norm(), 1e-12);
  EXPECT_LT((s.vel - 15.0 / 8.0 * (b - a) / 1.7).norm(), 1e-12);
}

TEST(QuinticTrajectory, RefusesBadParameters) {
  EXPECT_THROW(QuinticTrajectory(Vector::Zero(2), Vector::Zero(3), 1.0), std::invalid_argument);
  EXPECT_THROW(QuinticTrajectory(Vector::Zero(2), Vector::Zero(2), 0.0), std::invalid_argument);
  EXPECT_THROW(QuinticTrajectory(Vector::Zero(2), Vector::Zero(2), -1.0), std::invalid_argument);
  EXPECT_THROW(QuinticTrajectory(Vector::Zero(2), Vector::Constant(2, NAN), 1.0), std::invalid_argument);
  try {
    QuinticTrajectory bad(Vector::Zero(2), Vector::Zero(2), -1.0);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("duration"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("> 0"), std::string::npos) << e.what();
  }
}

TEST(SinusoidTrajectory, HasNoEndAndFollowsTheFormula) {
  const auto sut = make_sinusoid();
  auto s = sut->make_sample();
  EXPECT_TRUE(std::isinf(sut->duration()));
  sut->evaluate(1.25, s);
  const double w1 = 2 * std::numbers::pi * 0.5;
  EXPECT_NEAR(s.pos[0], 0.2 + 0.5 * std::sin(w1 * 1.25), 1e-14);
  EXPECT_NEAR(s.vel[0], 0.5 * w1 * std::cos(w1 * 1.25), 1e-13);
  EXPECT_NEAR(s.acc[0], -0.5 * w1 * w1 * std::sin(w1 * 1.25), 1e-12);
}

TEST(SinusoidTrajectory, RefusesBadParameters) {
  const Vector one = Vector::Ones(2);
  EXPECT_THROW(SinusoidTrajectory(one, Vector::Ones(3), one, one), std::invalid_argument);
  EXPECT_THROW(SinusoidTrajectory(one, one, -one, one), std::invalid_argument);
  EXPECT_THROW(SinusoidTrajectory(one, one, one, Vector::Constant(2, INFINITY)), std::invalid_argument);
  try {
    SinusoidTrajectory bad(one, one, Vector::Constant(2, -1.0), one);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("frequency_hz[0]"), std::string::npos) << e.what();
  }
}

TEST(TrapezoidalLineTrajectory, SeedCLineTakesSevenTenthsOfASecond) {
  const TrapezoidalLineTrajectory sut(Vector2(0.4, 0.3), Vector2(0.4, -0.3), 1.0, 0.1);
  EXPECT_NEAR(sut.duration(), 0.7, 1e-12);
  EXPECT_DOUBLE_EQ(sut.peak_speed(), 1.0);
}

TEST(TrapezoidalLineTrajectory, ReachesTheGoalAtDurationAndHoldsIt) {
  const TrapezoidalLineTrajectory sut(Vector2(0.4, 0.3), Vector2(0.4, -0.3), 1.0, 0.1);
  auto s = sut.make_sample();
  for (double t : {0.7, 0.7 + 1e-12, 5.0}) {
    sut.evaluate(t, s);
    EXPECT_LT((s.pos - Vector2(0.4, -0.3)).norm(), 1e-12) << t;
    EXPECT_EQ(s.vel.norm(), 0.0) << t;
    EXPECT_EQ(s.acc.norm(), 0.0) << t;
  }
  sut.evaluate(0.7 - 1e-9, s);
  EXPECT_LT((s.pos - Vector2(0.4, -0.3)).norm(), 1e-9);
}

TEST(TrapezoidalLineTrajectory, SpeedNeverExceedsTheMaximumAndStaysOnTheLine) {
  const TrapezoidalLineTrajectory sut(Vector2(0.4, 0.3), Vector2(0.4, -0.3), 1.0, 0.1);
  auto s = sut.make_sample();
  double peak = 0.0;
  for (int k = 0; k <= 800; ++k) {
    const double t = 0.001 * k;
    sut.evaluate(t, s);
    peak = std::max(peak, s.vel.norm());
    EXPECT_LE(s.vel.norm(), 1.0 + 1e-12) << t;
    EXPECT_NEAR(s.pos[0], 0.4, 1e-12) << t;
    EXPECT_LE(s.acc.norm(), 10.0 + 1e-9) << t;  // a = v_max / accel_time
  }
  EXPECT_NEAR(peak, 1.0, 1e-12);
  sut.evaluate(0.05, s);  // halfway through the acceleration: half speed, heading −y
  EXPECT_NEAR(s.vel[1], -0.5, 1e-12);
  sut.evaluate(0.35, s);  // mid cruise, mid line
  EXPECT_NEAR(s.pos[1], 0.0, 1e-12);
}

TEST(TrapezoidalLineTrajectory, ShortLineGivesATriangularProfile) {
  // 0.05 m < v_max·accel_time = 0.1 m: the peak speed is distance/accel_time = 0.5 m/s.
  const TrapezoidalLineTrajectory sut(Vector2(0.0, 0.0), Vector2(0.03, 0.04), 1.0, 0.1);
  auto s = sut.make_sample();
  EXPECT_NEAR(sut.peak_speed(), 0.5, 1e-12);
  EXPECT_NEAR(sut.duration(), 0.2, 1e-12);
  sut.evaluate(0.1, s);
  EXPECT_NEAR(s.vel.norm(), 0.5, 1e-12);
  EXPECT_LT((s.pos - Vector2(0.015, 0.02)).norm(), 1e-12);
  sut.evaluate(0.2, s);
  EXPECT_LT((s.pos - Vector2(0.03, 0.04)).norm(), 1e-12);
}

TEST(TrapezoidalLineTrajectory, RefusesBadParameters) {
  const Vector2 a(0, 0), b(1, 0);
  EXPECT_THROW(TrapezoidalLineTrajectory(a, b, 0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(TrapezoidalLineTrajectory(a, b, -1.0, 0.1), std::invalid_argument);
  EXPECT_THROW(TrapezoidalLineTrajectory(a, b, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(TrapezoidalLineTrajectory(a, b, NAN, 0.1), std::invalid_argument);
  EXPECT_THROW(TrapezoidalLineTrajectory(Vector2(NAN, 0), b, 1.0, 0.1), std::invalid_argument);
  try {
    TrapezoidalLineTrajectory bad(a, b, 1.0, -0.2);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("accel_time"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace robosync::control
