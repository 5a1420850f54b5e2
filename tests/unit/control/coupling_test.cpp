#include "robosync/control/coupling.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace robosync::control {
namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no exception>";
}

std::vector<std::pair<int, int>> edge_list(const CouplingGraph& g) {
  std::vector<std::pair<int, int>> out;
  for (const auto& e : g.edges()) out.emplace_back(e.robot, e.peer);
  std::sort(out.begin(), out.end());
  return out;
}

// ---------------------------------------------------------------------------------------------
// CouplingGraph

TEST(CouplingGraph, AllToAllCouplesEveryOrderedPair) {
  const auto sut = CouplingGraph::all_to_all(3, Vector::Constant(2, 0.5));
  const std::vector<std::pair<int, int>> expected{{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}};
  EXPECT_EQ(edge_list(sut), expected);
  EXPECT_EQ(sut.peers_of(1), (std::vector<int>{0, 2}));
  ASSERT_NE(sut.gain(2, 0), nullptr);
  EXPECT_EQ(*sut.gain(2, 0), Vector::Constant(2, 0.5));
}

TEST(CouplingGraph, RingCouplesNeighboursBothWays) {
  const auto sut = CouplingGraph::ring(4, Vector::Constant(1, 1.0));
  const std::vector<std::pair<int, int>> expected{{0, 1}, {0, 3}, {1, 0}, {1, 2},
                                                  {2, 1}, {2, 3}, {3, 0}, {3, 2}};
  EXPECT_EQ(edge_list(sut), expected);
  EXPECT_EQ(sut.peers_of(0), (std::vector<int>{1, 3}));
  EXPECT_EQ(sut.gain(0, 2), nullptr);
}

TEST(CouplingGraph, RingOfTwoHasOneNeighbourEach) {
  const auto sut = CouplingGraph::ring(2, Vector::Constant(1, 1.0));
  EXPECT_EQ(edge_list(sut), (std::vector<std::pair<int, int>>{{0, 1}, {1, 0}}));
}

TEST(CouplingGraph, StarCouplesEveryRobotWithTheCenter) {
  const auto sut = CouplingGraph::star(4, 2, Vector::Constant(1, 1.0));
  const std::vector<std::pair<int, int>> expected{{0, 2}, {1, 2}, {2, 0}, {2, 1}, {2, 3}, {3, 2}};
  EXPECT_EQ(edge_list(sut), expected);
  EXPECT_EQ(sut.peers_of(2), (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(sut.peers_of(0), (std::vector<int>{2}));
  EXPECT_THROW((void)CouplingGraph::star(4, 4, Vector::Ones(1)), std::invalid_argument);
}

TEST(CouplingGraph, FromMatrixTurnsZeroIntoNoEdge) {
  Matrix k(3, 3);
  k << 0, 0.5, 0,  //
      0, 0, 2.0,   //
      0.25, 0, 0;
  const auto sut = CouplingGraph::from_matrix(k, 2);
  EXPECT_EQ(edge_list(sut), (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {2, 0}}));
  EXPECT_EQ(*sut.gain(1, 2), Vector::Constant(2, 2.0));
}

TEST(CouplingGraph, FromMatrixRefusesNegativeOrNonFiniteEntriesNamingThem) {
  Matrix k = Matrix::Zero(3, 3);
  k(1, 2) = -0.5;
  EXPECT_TRUE(contains(message_of([&] { (void)CouplingGraph::from_matrix(k, 2); }), "(1, 2)"));
  k(1, 2) = NAN;
  EXPECT_TRUE(contains(message_of([&] { (void)CouplingGraph::from_matrix(k, 2); }), "(1, 2)"));
  k(1, 2) = 0.0;
  k(0, 0) = 1.0;
  EXPECT_TRUE(contains(message_of([&] { (void)CouplingGraph::from_matrix(k, 2); }), "(0, 0)"));
  EXPECT_THROW((void)CouplingGraph::from_matrix(Matrix::Zero(2, 3), 2), std::invalid_argument);
}

TEST(CouplingGraph, AddEdgeRefusesSelfEdgesBadIndicesSizesAndGains) {
  CouplingGraph sut(3, 2);
  EXPECT_TRUE(contains(message_of([&] { sut.add_edge(1, 1, Vector::Ones(2)); }), "itself"));
  EXPECT_TRUE(contains(message_of([&] { sut.add_edge(0, 3, Vector::Ones(2)); }), "[0, 2]"));
  EXPECT_TRUE(contains(message_of([&] { sut.add_edge(-1, 0, Vector::Ones(2)); }), "[0, 2]"));
  EXPECT_TRUE(contains(message_of([&] { sut.add_edge(0, 1, Vector::Ones(3)); }), "dof = 2"));
  const std::string neg = message_of([&] { sut.add_edge(0, 1, Vector::Constant(2, -1.0)); });
  EXPECT_TRUE(contains(neg, "positive semi-definite")) << neg;
  EXPECT_TRUE(contains(neg, "add_edge(0, 1)")) << neg;
  EXPECT_THROW(sut.add_edge(0, 1, Vector::Zero(2)), std::invalid_argument);
  EXPECT_THROW(sut.add_edge(0, 1, Vector::Constant(2, INFINITY)), std::invalid_argument);
  EXPECT_TRUE(sut.edges().empty());
  EXPECT_THROW(CouplingGraph(0, 2), std::invalid_argument);
  EXPECT_THROW(CouplingGraph(2, 0), std::invalid_argument);
}

TEST(CouplingGraph, AZeroGainLeavesAJointUncoupledButAnEdgeNeedsOneCoupledJoint) {
  CouplingGraph sut(2, 2);
  sut.add_edge(0, 1, (Vector(2) << 1.5, 0.0).finished());
  ASSERT_NE(sut.gain(0, 1), nullptr);
  EXPECT_EQ((*sut.gain(0, 1))[1], 0.0);
  const std::string none = message_of([&] { sut.add_edge(1, 0, Vector::Zero(2)); });
  EXPECT_TRUE(contains(none, "at least one coupled joint")) << none;
  // M_c stays nonsingular with an uncoupled joint: joint 2 is I on its block.
  EXPECT_TRUE(std::isfinite(sut.condition_number()));
}

TEST(CouplingGraph, AddEdgeReplacesAnExistingEdge) {
  CouplingGraph sut(2, 1);
  sut.add_edge(0, 1, Vector::Constant(1, 1.0));
  sut.add_edge(0, 1, Vector::Constant(1, 3.0));
  ASSERT_EQ(sut.edges().size(), 1u);
  EXPECT_EQ((*sut.gain(0, 1))[0], 3.0);
}

TEST(CouplingGraph, CouplingMatrixHasTheLemmaBlocks) {
  CouplingGraph sut(2, 2);
  Vector k01(2), k10(2);
  k01 << 0.5, 2.0;
  k10 << 1.5, 0.25;
  sut.add_edge(0, 1, k01);
  sut.add_edge(1, 0, k10);
  Matrix expected(4, 4);
  expected << 1.5, 0, -0.5, 0,  //
      0, 3.0, 0, -2.0,          //
      -1.5, 0, 2.5, 0,          //
      0, -0.25, 0, 1.25;
  EXPECT_TRUE(sut.coupling_matrix().isApprox(expected, 1e-15));
}

/// Random graphs for the lemma: random p ∈ [2, 8], n ∈ [1, 4], a random subset of the directed
/// edges, random positive diagonal gains.
CouplingGraph random_graph(std::mt19937& rng) {
  std::uniform_int_distribution<int> robots(2, 8), dofs(1, 4);
  std::uniform_real_distribution<double> gain(0.01, 5.0), coin(0.0, 1.0);
  const int p = robots(rng);
  const int n = dofs(rng);
  CouplingGraph g(p, n);
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < p; ++j) {
      if (i == j || coin(rng) < 0.4) continue;
      Vector k(n);
      for (int c = 0; c < n; ++c) k[c] = gain(rng);
      g.add_edge(i, j, k);
    }
  return g;
}

TEST(CouplingGraph, LemmaHoldsOnRandomGraphs) {
  std::mt19937 rng(20040517);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    // Arrange
    const CouplingGraph sut = random_graph(rng);
    const int p = sut.robots();
    const int n = sut.dof();
    const Matrix Mc = sut.coupling_matrix();
    Vector qd(n);
    for (int c = 0; c < n; ++c) qd[c] = normal(rng);
    const Vector Qd = qd.replicate(p, 1);
    // Act
    const Eigen::FullPivLU<Matrix> lu(Mc);
    const Vector solution = lu.solve(Qd);
    // Assert: nonsingular; all q_i = q_d is mapped to [q_d … q_d]; and it is the only solution.
    EXPECT_EQ(lu.rank(), p * n) << "trial " << trial;
    EXPECT_LT((Mc * Qd - Qd).norm(), 1e-12 * (1.0 + Qd.norm())) << "trial " << trial;
    EXPECT_LT((solution - Qd).norm(), 1e-9 * (1.0 + Qd.norm())) << "trial " << trial;
    // And the per-joint condition number agrees with the SVD of the whole matrix.
    const Eigen::JacobiSVD<Matrix> svd(Mc);
    const auto& sv = svd.singularValues();
    EXPECT_NEAR(sut.condition_number(), sv(0) / sv(sv.size() - 1), 1e-9 * sut.condition_number())
        << "trial " << trial;
  }
}

TEST(CouplingGraph, ValidateRefusesAnIllConditionedGraphStatingTheConditionNumber) {
  const auto sut = CouplingGraph::all_to_all(3, Vector::Constant(2, 1e9));
  const double cond = sut.condition_number();
  EXPECT_GT(cond, 1e8);
  std::ostringstream expected;
  expected.precision(4);
  expected << cond;
  const std::string msg = message_of([&] { sut.validate(1e8); });
  EXPECT_TRUE(contains(msg, "condition number " + expected.str())) << msg;
  EXPECT_TRUE(contains(msg, "1e+08")) << msg;
  EXPECT_NO_THROW(CouplingGraph::all_to_all(3, Vector::Constant(2, 1.0)).validate());
}

TEST(CouplingGraph, ConditionNumberOfUncoupledRobotsIsOne) {
  EXPECT_DOUBLE_EQ(CouplingGraph(4, 3).condition_number(), 1.0);
}

// ---------------------------------------------------------------------------------------------
// CoupledReference

struct PeerState {
  Vector q, qd, qdd;
};

class CoupledReferenceTest : public ::testing::Test {
 protected:
  static constexpr int n = 2;
  CoupledReferenceTest() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0), g(0.1, 0.9);
    auto rnd = [&](double lo) {
      Vector v(n);
      for (int c = 0; c < n; ++c) v[c] = lo < 0 ? u(rng) : g(rng);
      return v;
    };
    des_q_ = rnd(-1);
    des_qd_ = rnd(-1);
    des_qdd_ = rnd(-1);
    own_q_ = rnd(-1);
    own_qd_ = rnd(-1);
    for (int s = 0; s < 3; ++s) {
      gains_.push_back(rnd(1));
      peers_.push_back(PeerState{rnd(-1), rnd(-1), rnd(-1)});
    }
  }
  std::vector<PeerInput> inputs(std::vector<double> weights) const {
    std::vector<PeerInput> in;
    for (std::size_t s = 0; s < peers_.size(); ++s)
      in.push_back(PeerInput{&peers_[s].q, &peers_[s].qd, &peers_[s].qdd, weights[s]});
    return in;
  }
  /// Seed A's formulas evaluated directly with the effective gains k[s].
  CoupledReference direct(const std::vector<Vector>& k, const Vector& own_qdd) const {
    CoupledReference r(n);
    r.q = des_q_;
    r.qd = des_qd_;
    r.qdd = des_qdd_;
    for (std::size_t s = 0; s < k.size(); ++s) {
      r.q -= k[s].asDiagonal() * (own_q_ - peers_[s].q);
      r.qd -= k[s].asDiagonal() * (own_qd_ - peers_[s].qd);
      r.qdd -= k[s].asDiagonal() * (own_qdd - peers_[s].qdd);
    }
    return r;
  }
  Vector des_q_, des_qd_, des_qdd_, own_q_, own_qd_;
  std::vector<Vector> gains_;
  std::vector<PeerState> peers_;
};

TEST_F(CoupledReferenceTest, MatchesADirectEvaluationOfSeedAFormulas) {
  // Arrange
  CoupledReferenceBuilder sut(n, gains_, MissingPeerPolicy::Drop);
  CoupledReference out(n);
  const Vector own_qdd = Vector::Constant(n, 0.3);
  // Act
  sut.compute(des_q_, des_qd_, des_qdd_, own_q_, own_qd_, inputs({1, 1, 1}), out);
  out.resolve_acceleration(own_qdd);
  // Assert
  const CoupledReference expected = direct(gains_, own_qdd);
  EXPECT_LT((out.q - expected.q).norm(), 1e-14);
  EXPECT_LT((out.qd - expected.qd).norm(), 1e-14);
  EXPECT_LT((out.qdd - expected.qdd).norm(), 1e-14);
  EXPECT_LT((out.own_accel_gain - (gains_[0] + gains_[1] + gains_[2])).norm(), 1e-15);
}

TEST_F(CoupledReferenceTest, ComputeSetsQddToTheBaseUntilResolved) {
  CoupledReferenceBuilder sut(n, gains_, MissingPeerPolicy::Drop);
  CoupledReference out(n);
  sut.compute(des_q_, des_qd_, des_qdd_, own_q_, own_qd_, inputs({1, 1, 1}), out);
  EXPECT_EQ(out.qdd, out.qdd_base);
}

TEST_F(CoupledReferenceTest, MissingPeerLeavesTheSum) {
  // Arrange: peer 1 gone (weight 0), and peer 2's state pointer null (also gone).
  CoupledReferenceBuilder sut(n, gains_, MissingPeerPolicy::Drop);
  CoupledReference out(n);
  auto in = inputs({1, 0, 1});
  in[2].qdd = nullptr;
  const Vector own_qdd = Vector::Constant(n, -0.2);
  // Act
  sut.compute(des_q_, des_qd_, des_qdd_, own_q_, own_qd_, in, out);
  out.resolve_acceleration(own_qdd);
  // Assert: exactly the reference with peer 0 alone, its gain unchanged.
  const CoupledReference expected = direct({gains_[0]}, own_qdd);
  EXPECT_LT((out.q - expected.q).norm(), 1e-14);
  EXPECT_LT((out.qd - expected.qd).norm(), 1e-14);
  EXPECT_LT((out.qdd - expected.qdd).norm(), 1e-14);
  EXPECT_EQ(out.own_accel_gain, gains_[0]);
}

TEST_F(CoupledReferenceTest, NoPeerLeavesTheDesiredTrajectory) {
  for (auto policy : {MissingPeerPolicy::Drop, MissingPeerPolicy::PreserveTotal}) {
    CoupledReferenceBuilder sut(n, gains_, policy);
    CoupledReference out(n);
    sut.compute(des_q_, des_qd_, des_qdd_, own_q_, own_qd_, inputs({0, 0, 0}), out);
    EXPECT_EQ(out.q, des_q_);
    EXPECT_EQ(out.qd, des_qd_);
    EXPECT_EQ(out.qdd_base, des_qdd_);
    EXPECT_EQ(out.own_accel_gain, Vector::Zero(n));
  }
}

TEST_F(CoupledReferenceTest, PreserveTotalKeepsTheSumOfGains) {
  // Arrange
  CoupledReferenceBuilder sut(n, gains_, MissingPeerPolicy::PreserveTotal);
  CoupledReference out(n);
  const Vector total = gains_[0] + gains_[1] + gains_[2];
  // Act: peer 1 missing.
  sut.compute(des_q_, des_qd_, des_qdd_, own_q_, own_qd_, inputs({1, 0, 1}), out);
  // Assert: Σ k = configured total; the present gains keep their ratio.
  EXPECT_LT((out.own_accel_gain - total).norm(), 1e-14);
  const Vector scale = total.cwiseQuotient(gains_[0] + gains_[2]);
  const Vector own_qdd = Vector::Zero(n);
  out.resolve_acceleration(own_qdd);
  const CoupledReference expected =
      direct({scale.cwiseProduct(gains_[0]), Vector::Zero(n), scale.cwiseProduct(gains_[2])}, own_qdd);
  EXPECT_LT((out.q - expected.q).norm(), 1e-14);
  EXPECT_LT((out.qdd - expected.qdd).norm(), 1e-14);
}

TEST_F(CoupledReferenceTest, PreserveTotalWeightsMultiplyAfterTheRescaling) {
  // One peer left, ramping in at w = 0.25: gain = 0.25 · total, so the ramp is not defeated.
  CoupledReferenceBuilder sut(n, gains_, MissingPeerPolicy::PreserveTotal);
  CoupledReference out(n);
  sut.compute(des_q_, des_qd_, des_qdd_, own_q_, own_qd_, inputs({0, 0.25, 0}), out);
  const Vector total = gains_[0] + gains_[1] + gains_[2];
  EXPECT_LT((out.own_accel_gain - 0.25 * total).norm(), 1e-14);
}

TEST_F(CoupledReferenceTest, WeightsScaleContinuouslyAndWeightZeroIsAbsent) {
  CoupledReferenceBuilder sut(n, gains_, MissingPeerPolicy::Drop);
  CoupledReference absent(n), out(n);
  sut.compute(des_q_, des_qd_, des_qdd_, own_q_, own_qd_, inputs({1, 0, 1}), absent);
  CoupledReference full(n);
  sut.compute(des_q_, des_qd_, des_qdd_, own_q_, own_qd_, inputs({1, 1, 1}), full);
  for (double w : {1e-12, 0.1, 0.5, 0.9}) {
    sut.compute(des_q_, des_qd_, des_qdd_, own_q_, own_qd_, inputs({1, w, 1}), out);
    // Affine in w: out = absent + w (full − absent).
    EXPECT_LT((out.q - (absent.q + w * (full.q - absent.q))).norm(), 1e-14) << w;
    EXPECT_LT((out.qd - (absent.qd + w * (full.qd - absent.qd))).norm(), 1e-14) << w;
    EXPECT_LT((out.qdd_base - (absent.qdd_base + w * (full.qdd_base - absent.qdd_base))).norm(), 1e-14) << w;
    EXPECT_LT((out.own_accel_gain - (absent.own_accel_gain + w * gains_[1])).norm(), 1e-14) << w;
  }
  // Weights above 1 are clamped to 1.
  sut.compute(des_q_, des_qd_, des_qdd_, own_q_, own_qd_, inputs({1, 3.0, 1}), out);
  EXPECT_LT((out.q - full.q).norm(), 1e-15);
}

TEST_F(CoupledReferenceTest, BuilderRefusesWrongSizes) {
  EXPECT_THROW(CoupledReferenceBuilder(n, {Vector::Ones(n + 1)}, MissingPeerPolicy::Drop), std::invalid_argument);
  EXPECT_THROW(CoupledReferenceBuilder(n, {Vector::Constant(n, -1.0)}, MissingPeerPolicy::Drop),
               std::invalid_argument);
  EXPECT_THROW(CoupledReferenceBuilder(0, {}, MissingPeerPolicy::Drop), std::invalid_argument);
}

}  // namespace
}  // namespace robosync::control
