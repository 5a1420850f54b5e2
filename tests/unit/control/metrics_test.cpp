#include "robosync/control/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace robosync::control {
namespace {

Vector v2(double a, double b) {
  Vector v(2);
  v << a, b;
  return v;
}

TEST(ErrorStats, KeepsFinalMaxAndRms) {
  ErrorStats sut;
  EXPECT_EQ(sut.rms(), 0.0);
  for (double e : {3.0, 4.0, 0.0}) sut.add(e);
  EXPECT_EQ(sut.final, 0.0);
  EXPECT_EQ(sut.max, 4.0);
  EXPECT_EQ(sut.samples, 3);
  EXPECT_DOUBLE_EQ(sut.rms(), std::sqrt(25.0 / 3.0));
}

TEST(SwarmMetrics, HandComputedStarOfThree) {
  // Arrange: star around robot 0 → undirected edges {0,1}, {0,2}; robots 1 and 2 not coupled.
  const auto graph = CouplingGraph::star(3, 0, Vector::Ones(2));
  SwarmMetrics sut(graph);
  const std::vector<Vector> q{v2(0, 0), v2(3, 4), v2(0, 1)};
  const std::vector<Vector> desired{v2(0, 0), v2(3, 3), v2(1, 1)};
  // Act
  sut.add(q, desired);
  // Assert: e01 = 5, e02 = 1 (e12 = √10 is not an edge).
  EXPECT_DOUBLE_EQ(sut.last_sync(0), 5.0);
  EXPECT_DOUBLE_EQ(sut.last_sync(1), 5.0);
  EXPECT_DOUBLE_EQ(sut.last_sync(2), 1.0);
  EXPECT_DOUBLE_EQ(sut.swarm_sync().final, 5.0);
  EXPECT_DOUBLE_EQ(sut.last_tracking(0), 0.0);
  EXPECT_DOUBLE_EQ(sut.last_tracking(1), 1.0);
  EXPECT_DOUBLE_EQ(sut.last_tracking(2), 1.0);
}

TEST(SwarmMetrics, OneDirectionIsEnoughForAnEdgeAndStatsAccumulate) {
  CouplingGraph graph(3, 1);
  graph.add_edge(2, 0, Vector::Ones(1));  // only 2 → 0
  SwarmMetrics sut(graph);
  const Vector z = Vector::Zero(1);
  sut.add({Vector::Constant(1, 1.0), z, Vector::Constant(1, 3.0)}, {z, z, z});
  sut.add({Vector::Constant(1, 1.0), z, Vector::Constant(1, 2.0)}, {z, z, z});
  EXPECT_DOUBLE_EQ(sut.last_sync(0), 1.0);
  EXPECT_DOUBLE_EQ(sut.last_sync(1), 0.0);  // no edge touches robot 1
  EXPECT_DOUBLE_EQ(sut.sync(2).max, 2.0);
  EXPECT_DOUBLE_EQ(sut.sync(2).final, 1.0);
  EXPECT_DOUBLE_EQ(sut.sync(2).rms(), std::sqrt((4.0 + 1.0) / 2.0));
  EXPECT_DOUBLE_EQ(sut.swarm_sync().max, 2.0);
  EXPECT_DOUBLE_EQ(sut.tracking(2).max, 3.0);
  EXPECT_DOUBLE_EQ(sut.tracking(2).final, 2.0);
  EXPECT_EQ(sut.tracking(1).samples, 2);
  EXPECT_EQ(sut.robots(), 3);
}

TEST(SwarmMetrics, ADivergedRobotsNanErrorIsNeverReadAsZero) {
  // std::max(0, NaN) is 0: a swarm whose arms all diverged once reported a final sync error of 0.
  const auto graph = CouplingGraph::all_to_all(3, Vector::Ones(2));
  SwarmMetrics sut(graph);
  const double nan = std::nan("");
  const std::vector<Vector> desired{v2(0, 0), v2(0, 0), v2(0, 0)};
  sut.add({v2(0, 0), v2(1, 0), v2(0, 0)}, desired);
  sut.add({v2(nan, 0), v2(0, 0), v2(0, 0)}, desired);
  EXPECT_TRUE(std::isnan(sut.last_sync(0)));
  EXPECT_TRUE(std::isnan(sut.last_sync(1))) << "every robot coupled to the diverged one";
  EXPECT_TRUE(std::isnan(sut.swarm_sync().final));
  EXPECT_TRUE(std::isnan(sut.swarm_sync().max));
  EXPECT_TRUE(std::isnan(sut.tracking(0).max));
  EXPECT_DOUBLE_EQ(sut.tracking(1).max, 1.0) << "the others' own tracking is unaffected";
  sut.add({v2(nan, nan), v2(nan, 0), v2(nan, 1)}, desired);
  EXPECT_TRUE(std::isnan(sut.swarm_sync().final)) << "all arms NaN";
}

TEST(SwarmMetrics, RefusesMismatchedInputs) {
  SwarmMetrics sut(CouplingGraph::all_to_all(2, Vector::Ones(1)));
  const Vector z = Vector::Zero(1);
  EXPECT_THROW(sut.add({z}, {z, z}), std::invalid_argument);
  EXPECT_THROW(sut.add({z, Vector::Zero(2)}, {z, z}), std::invalid_argument);
  EXPECT_THROW((void)sut.tracking(5), std::out_of_range);
}

}  // namespace
}  // namespace robosync::control
