// WaypointTrajectory: the interpolation a ROS 2 JointTrajectory is turned into (docs/ros2.md).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "robosync/control/waypoint_trajectory.hpp"

namespace robosync::control {
namespace {

Vector v2(double a, double b) { return (Vector(2) << a, b).finished(); }

/// Central differences of the position and velocity against the reported velocity and acceleration.
void expect_consistent_derivatives(const Trajectory& sut, double from, double to) {
  TrajectorySample s = sut.make_sample(), lo = sut.make_sample(), hi = sut.make_sample();
  const double h = 1e-6;
  for (double t = from + 2 * h; t < to - 2 * h; t += (to - from) / 97.0) {
    sut.evaluate(t, s);
    sut.evaluate(t - h, lo);
    sut.evaluate(t + h, hi);
    for (int k = 0; k < sut.dim(); ++k) {
      EXPECT_NEAR((hi.pos[k] - lo.pos[k]) / (2 * h), s.vel[k], 1e-5 * (1 + std::abs(s.vel[k]))) << "t " << t;
      EXPECT_NEAR((hi.vel[k] - lo.vel[k]) / (2 * h), s.acc[k], 1e-4 * (1 + std::abs(s.acc[k]))) << "t " << t;
    }
  }
}

TEST(WaypointTrajectory, AQuinticSegmentMeetsPositionVelocityAndAccelerationAtBothEnds) {
  const WaypointTrajectory sut({{0.0, v2(0.1, -0.2), v2(0.5, 0.0), v2(-1.0, 2.0)},
                                {0.8, v2(0.6, 0.3), v2(-0.2, 0.4), v2(0.5, 0.0)},
                                {2.0, v2(0.0, 0.0), v2(0.0, 0.0), v2(0.0, 0.0)}});
  EXPECT_EQ(sut.order(0), 5);
  EXPECT_EQ(sut.order(1), 5);
  TrajectorySample s = sut.make_sample();
  sut.evaluate(0.8 - 1e-12, s);
  EXPECT_NEAR(s.pos[0], 0.6, 1e-9);
  EXPECT_NEAR(s.vel[1], 0.4, 1e-9);
  EXPECT_NEAR(s.acc[0], 0.5, 1e-9);
  sut.evaluate(0.8 + 1e-12, s);
  EXPECT_NEAR(s.pos[1], 0.3, 1e-9);
  EXPECT_NEAR(s.vel[0], -0.2, 1e-9);
  EXPECT_NEAR(s.acc[1], 0.0, 1e-9);
  sut.evaluate(1e-12, s);
  EXPECT_NEAR(s.vel[0], 0.5, 1e-9);
  EXPECT_NEAR(s.acc[1], 2.0, 1e-9);
  expect_consistent_derivatives(sut, 0.0, 0.8);
  expect_consistent_derivatives(sut, 0.8, 2.0);
}

TEST(WaypointTrajectory, VelocitiesAloneGiveACubicAndPositionsAloneAStraightLine) {
  const WaypointTrajectory sut({{0.0, v2(0, 0), v2(0, 0), v2(0, 0)},
                                {1.0, v2(1, 2), v2(0.5, 0.5), Vector()},
                                {2.0, v2(2, 2), Vector(), Vector()}});
  EXPECT_EQ(sut.order(0), 3);
  EXPECT_EQ(sut.order(1), 1);
  TrajectorySample s = sut.make_sample();
  sut.evaluate(1.0 - 1e-12, s);
  EXPECT_NEAR(s.vel[0], 0.5, 1e-9);
  EXPECT_NEAR(s.pos[1], 2.0, 1e-9);
  sut.evaluate(1.5, s);
  EXPECT_DOUBLE_EQ(s.pos[0], 1.5);
  EXPECT_DOUBLE_EQ(s.vel[0], 1.0);
  EXPECT_DOUBLE_EQ(s.vel[1], 0.0);
  EXPECT_DOUBLE_EQ(s.acc[0], 0.0);
  expect_consistent_derivatives(sut, 0.0, 1.0);
}

TEST(WaypointTrajectory, TheLastPositionIsHeldAtRestAndASingleWaypointIsAHold) {
  const WaypointTrajectory sut({{0.0, v2(0, 0), v2(1, 1), v2(0, 0)}, {0.5, v2(0.3, -0.3), v2(0.2, 0), v2(0, 0)}});
  TrajectorySample s = sut.make_sample();
  sut.evaluate(10.0, s);
  EXPECT_EQ(s.pos, v2(0.3, -0.3));
  EXPECT_EQ(s.vel, v2(0, 0));
  EXPECT_EQ(s.acc, v2(0, 0));
  EXPECT_DOUBLE_EQ(sut.duration(), 0.5);
  const WaypointTrajectory hold({{0.0, v2(0.7, 0.1), Vector(), Vector()}});
  hold.evaluate(3.0, s);
  EXPECT_EQ(s.pos, v2(0.7, 0.1));
  EXPECT_EQ(s.vel, v2(0, 0));
}

TEST(WaypointTrajectory, RandomQuinticChainsAreSmoothAtEveryJoin) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Waypoint> w;
    double t = 0.0;
    for (int i = 0; i < 5; ++i) {
      w.push_back({t, Vector::NullaryExpr(3, [&] { return u(rng); }), Vector::NullaryExpr(3, [&] { return u(rng); }),
                   Vector::NullaryExpr(3, [&] { return u(rng); })});
      t += 0.2 + (u(rng) + 1.0);
    }
    const WaypointTrajectory sut(w);
    TrajectorySample before = sut.make_sample(), after = sut.make_sample();
    for (std::size_t i = 1; i + 1 < w.size(); ++i) {
      sut.evaluate(w[i].t - 1e-10, before);
      sut.evaluate(w[i].t + 1e-10, after);
      EXPECT_LT((before.pos - after.pos).norm(), 1e-8);
      EXPECT_LT((before.vel - after.vel).norm(), 1e-7);
      EXPECT_LT((before.acc - after.acc).norm(), 1e-6);
      EXPECT_LT((after.pos - w[i].pos).norm(), 1e-8);
    }
  }
}

TEST(WaypointTrajectory, RefusesWhatCannotBeInterpolatedSayingWhere) {
  auto refused = [](std::vector<Waypoint> w) -> std::string {
    try {
      const WaypointTrajectory sut(std::move(w));
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_NE(refused({}).find("no waypoints"), std::string::npos);
  EXPECT_NE(refused({{0.5, v2(0, 0), {}, {}}}).find("t must be 0"), std::string::npos);
  EXPECT_NE(refused({{0.0, v2(0, 0), {}, {}}, {0.0, v2(1, 1), {}, {}}}).find("waypoint 1: t must be later"), std::string::npos);
  EXPECT_NE(refused({{0.0, v2(0, 0), {}, {}}, {1.0, Vector::Zero(3), {}, {}}}).find("waypoint 1: pos has 3 entries, expected 2"),
            std::string::npos);
  EXPECT_NE(refused({{0.0, v2(0, 0), {}, {}}, {1.0, v2(0, 0), Vector::Zero(1), {}}}).find("vel has 1 entries"), std::string::npos);
  EXPECT_NE(refused({{0.0, v2(0, 0), {}, {}}, {1.0, v2(0, NAN), {}, {}}}).find("pos[1] is not finite"), std::string::npos);
  EXPECT_NE(refused({{0.0, v2(0, 0), {}, {}}, {INFINITY, v2(0, 0), {}, {}}}).find("t is not finite"), std::string::npos);
}

}  // namespace
}  // namespace robosync::control
