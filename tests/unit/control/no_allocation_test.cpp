// The control step never allocates: every operator new and malloc in this executable is counted,
// and the count must not move across trajectory evaluation, reference building and PdPlusController::update
// (its own executable, because it replaces the global operator new).

#include <gtest/gtest.h>

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "robosync/control/coupling.hpp"
#include "robosync/control/optimal_torque.hpp"
#include "robosync/control/pd_plus.hpp"
#include "robosync/control/sliding_mode.hpp"
#include "robosync/control/trajectory.hpp"
#include "robosync/control/waypoint_trajectory.hpp"
#include "robosync/plants/planar_arm.hpp"

#include "support/allocation_counter.hpp"

namespace robosync::control {
namespace {

struct PlantCase {
  std::string name;
  std::function<plants::PlanarArm()> make;
};

plants::PlanarArm make_two_link_vertical() {
  return plants::PlanarArm({plants::PlanarLink::uniform_rod(0.5, 2.0), plants::PlanarLink::uniform_rod(0.4, 1.0)},
                           plants::Plane::Vertical, 9.81);
}

using Param = std::tuple<PlantCase, AccelerationSource, MissingPeerPolicy>;

std::string case_name(const ::testing::TestParamInfo<Param>& param_info) {
  const auto& [plant, source, policy] = param_info.param;
  return plant.name + (source == AccelerationSource::Implicit ? "_Implicit" : "_Previous") +
         (policy == MissingPeerPolicy::Drop ? "_Drop" : "_PreserveTotal");
}

class ControlStepAllocation
    : public ::testing::TestWithParam<Param> {};

TEST_P(ControlStepAllocation, UpdateAllocatesNothing) {
  // Arrange (allocations allowed here)
  const auto& [plant, source, policy] = GetParam();
  const plants::PlanarArm arm = plant.make();
  const int n = arm.dof();
  PdPlusController sut(arm.clone(), Vector::Constant(n, 100.0), Vector::Constant(n, 20.0), source);
  CoupledReferenceBuilder builder(n, {Vector::Constant(n, 0.2), Vector::Constant(n, 0.3)}, policy);
  CoupledReference ref(n);
  const SinusoidTrajectory desired(Vector::Zero(n), Vector::Constant(n, 0.5), Vector::Constant(n, 0.5),
                                   Vector::Zero(n));
  const TrapezoidalLineTrajectory line(Vector2(0.4, 0.3), Vector2(0.4, -0.3), 1.0, 0.1);
  const QuinticTrajectory quintic(Vector::Zero(n), Vector::Ones(n), 1.0);
  TrajectorySample d = desired.make_sample();
  TrajectorySample x = line.make_sample();
  TrajectorySample qs = quintic.make_sample();
  const Vector q = Vector::Constant(n, 0.3), qd = Vector::Constant(n, -0.1), qdd = Vector::Constant(n, 0.2);
  const Vector pq = Vector::Constant(n, 0.1), pqd = Vector::Zero(n), pqdd = Vector::Ones(n);
  std::vector<PeerInput> peers{{&pq, &pqd, &pqdd, 1.0}, {&pq, &pqd, &pqdd, 0.0}};
  Vector u(n), qdd_expected(n);
  ControlStatus status = ControlStatus::Ok;

  // Act
  const long before = robosync::testing::allocation_count();
  for (int k = 0; k < 100; ++k) {
    const double t = 0.01 * k;
    desired.evaluate(t, d);
    line.evaluate(t, x);
    quintic.evaluate(t, qs);
    peers[1].weight = 0.01 * k;  // a peer ramping in
    builder.compute(d.pos, d.vel, d.acc, q, qd, peers, ref);
    const ControlInput in{t, &q, &qd, &qdd, &ref};
    status = sut.update(in, u, qdd_expected);
  }
  const long after = robosync::testing::allocation_count();

  // Assert
  EXPECT_EQ(status, ControlStatus::Ok);
  EXPECT_EQ(after - before, 0) << "allocations in the control step";
}

class OptimalTorqueAllocation : public ::testing::TestWithParam<PlantCase> {};

TEST_P(OptimalTorqueAllocation, UpdateAllocatesNothingWithOrWithoutDampingAndSaturation) {
  // Arrange
  const plants::PlanarArm arm = GetParam().make();
  const int n = arm.dof();
  OptimalTorqueParams p;
  p.tau_max = Vector::Constant(n, 5.0);
  p.null_space = NullSpaceSchedule{0.0, 1e-3, 20.0};
  OptimalTorqueController sut(arm.clone(), p);
  auto diag = sut.make_diagnostics();
  const TrapezoidalLineTrajectory line(Vector2(0.3, 0.1), Vector2(0.3, -0.1), 0.5, 0.1);
  TrajectorySample x = line.make_sample();
  Vector q = Vector::Constant(n, 0.4), qd = Vector::Constant(n, 0.3), u(n);
  int ok = 0, damped = 0, saturated = 0;

  // Act: regular states, a near-singular one (the damped inverse acts) and big errors (saturation)
  const long before = robosync::testing::allocation_count();
  for (int k = 0; k < 100; ++k) {
    line.evaluate(0.01 * k, x);
    q.setConstant(k % 10 == 0 ? 1e-7 : 0.4 + 0.01 * k);
    const TaskReference ref{x.pos, x.vel, x.acc, Vector2(0.1, 0.2)};
    ok += sut.update(ref, q, qd, u, diag) == OptimalTorqueStatus::Ok ? 1 : 0;
    damped += diag.damping > 0.0 ? 1 : 0;
    saturated += diag.saturated ? 1 : 0;
  }
  const long after = robosync::testing::allocation_count();

  // Assert
  EXPECT_EQ(ok, 100);
  EXPECT_GT(damped, 0) << "the near-singular branch ran";
  EXPECT_GT(saturated, 0) << "the saturation branch ran";
  EXPECT_EQ(after - before, 0) << "allocations in OptimalTorqueController::update";
}

INSTANTIATE_TEST_SUITE_P(Plants, OptimalTorqueAllocation,
                         ::testing::Values(PlantCase{"SeedBScara", plants::make_seed_b_scara},
                                           PlantCase{"ThreeLinkRedundant", plants::make_seed_c_redundant_arm}),
                         [](const ::testing::TestParamInfo<PlantCase>& i) { return i.param.name; });

TEST(SlidingModeStepAllocation, UpdateAllocatesNothingThroughHandOverAndDeadBand) {
  // Arrange: a wide dead-band and an arm starting off the line, so the loop passes the
  // proportional phase, the hand-over and both sides of the dead-band; with the arm's model, as
  // a swarm's agents build it (the reported acceleration is its forward dynamics).
  SlidingModeOptions o;
  o.dead_band_width = Vector2::Constant(0.05);
  SlidingModeController sut(o, std::make_unique<plants::PlanarArm>(plants::make_seed_b_scara()));
  CoupledReferenceBuilder builder(2, {Vector::Constant(2, 0.2)}, MissingPeerPolicy::Drop);
  CoupledReference ref(2);
  const QuinticTrajectory move(Vector::Zero(2), Vector::Ones(2), 1.0);
  TrajectorySample d = move.make_sample();
  Vector q = Vector::Constant(2, 0.3), qd = Vector::Zero(2), qdd = Vector::Zero(2);
  const Vector pq = Vector::Constant(2, 0.1), pqd = Vector::Zero(2), pqdd = Vector::Ones(2);
  const std::vector<PeerInput> peers{{&pq, &pqd, &pqdd, 1.0}};
  Vector u(2), qdd_expected(2);
  bool handed_over_during_loop = false;

  // Act
  const long before = robosync::testing::allocation_count();
  for (int k = 0; k < 200; ++k) {
    const double t = 0.005 * k;
    move.evaluate(t, d);
    builder.compute(d.pos, d.vel, d.acc, q, qd, peers, ref);
    (void)sut.update({t, &q, &qd, &qdd, &ref}, u, qdd_expected);
    handed_over_during_loop = handed_over_during_loop || sut.handed_over();
    qd = -5.0 * (q - ref.q);  // walk the state onto the line
    q += 0.005 * qd;
  }
  const long after = robosync::testing::allocation_count();

  // Assert
  EXPECT_TRUE(handed_over_during_loop);
  EXPECT_EQ(after - before, 0) << "allocations in the sliding-mode step";
}

TEST(WaypointTrajectoryAllocation, EvaluateAllocatesNothingOnAnySegmentOrHold) {
  const WaypointTrajectory sut({{0.0, Vector::Zero(3), Vector::Ones(3), Vector::Zero(3)},
                                {0.5, Vector::Constant(3, 0.4), Vector::Zero(3), Vector::Zero(3)},
                                {1.0, Vector::Constant(3, 0.2), Vector::Zero(3), Vector()},
                                {1.5, Vector::Constant(3, 0.1), Vector(), Vector()}});
  TrajectorySample s = sut.make_sample();
  const long before = robosync::testing::allocation_count();
  for (int k = -10; k < 200; ++k) sut.evaluate(0.01 * k, s);
  EXPECT_EQ(robosync::testing::allocation_count() - before, 0) << "allocations in WaypointTrajectory::evaluate";
}

TEST(AllocationCounter, SeesOperatorNewAndEigenTemporaries) {
  long before = robosync::testing::allocation_count();
  std::vector<int> v;
  v.resize(static_cast<std::size_t>(before % 7 + 100));
  EXPECT_GE(robosync::testing::allocation_count() - before, 1);
  EXPECT_GE(v.size(), 100u);
  const Eigen::MatrixXd a = Eigen::MatrixXd::Ones(8, 8);
  before = robosync::testing::allocation_count();
  const Eigen::MatrixXd b = a * a;  // a heap temporary through Eigen's aligned malloc
  EXPECT_GE(robosync::testing::allocation_count() - before, 1);
  EXPECT_EQ(b(0, 0), 8.0);
}

INSTANTIATE_TEST_SUITE_P(
    PlantsModesPolicies, ControlStepAllocation,
    ::testing::Combine(::testing::Values(PlantCase{"TwoLinkVertical", make_two_link_vertical},
                                         PlantCase{"SeedBScara", plants::make_seed_b_scara},
                                         PlantCase{"ThreeLinkRedundant", plants::make_seed_c_redundant_arm}),
                       ::testing::Values(AccelerationSource::Implicit, AccelerationSource::Previous),
                       ::testing::Values(MissingPeerPolicy::Drop, MissingPeerPolicy::PreserveTotal)),
    case_name);

}  // namespace
}  // namespace robosync::control
