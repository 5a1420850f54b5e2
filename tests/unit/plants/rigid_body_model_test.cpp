// forward_dynamics / inverse_dynamics / kinetic_energy on every plant, at seeded random states.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <bit>
#include <cstdint>
#include <stdexcept>

#include "plant_models.hpp"
#include "robosync/plants/rigid_body_model.hpp"

namespace robosync::plants {
namespace {

using testing::ModelCase;
using testing::RandomStates;

constexpr int kSamples = 200;

class DynamicsAlgorithms : public ::testing::TestWithParam<ModelCase> {
 protected:
  PlanarArm sut = GetParam().make();
  int n = sut.dof();
  DynamicsWorkspace ws{n};
};

TEST_P(DynamicsAlgorithms, InverseDynamicsUndoesForwardDynamics) {
  RandomStates rnd(31);
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(n);
    const Vector qd = rnd.velocities(n);
    const Vector u = rnd.uniform(n, -10.0, 10.0);
    Vector qdd(n);
    Vector u_back(n);

    forward_dynamics(sut, q, qd, u, qdd, ws);
    inverse_dynamics(sut, q, qd, qdd, u_back, ws);

    EXPECT_LT((u_back - u).norm(), 1e-9 * (1.0 + u.norm())) << "q = " << q.transpose();
  }
}

// Up to 3 joints forward_dynamics solves M q̈ = rhs with its own small Cholesky (rigid_body_model.cpp):
// it must give Eigen's LLT result bit for bit, so that no run changes by a bit with it.
TEST_P(DynamicsAlgorithms, ForwardDynamicsIsEigensLltSolveBitForBit) {
  RandomStates rnd(34);
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(n);
    Vector qd = rnd.velocities(n);
    Vector u = rnd.uniform(n, -10.0, 10.0);
    if (k % 10 == 0) u.setZero();  // zeros on the right-hand side take Eigen's zero-skipping branches
    if (k % 7 == 3) qd.setZero();  // an arm at rest: C q̇ sums zeros, whose signs must come out as Eigen's
    if (k % 7 == 3 && k % 2 == 1) u.setConstant(-0.0);
    Vector qdd(n);
    forward_dynamics(sut, q, qd, u, qdd, ws);

    Matrix M(n, n), C(n, n);
    Vector g(n);
    sut.mass_matrix(q, M);
    sut.coriolis_matrix(q, qd, C);
    sut.gravity(q, g);
    Vector rhs = -C.lazyProduct(qd);
    rhs.array() += sut.input_gain().array() * u.array() - g.array() - sut.viscous_friction().array() * qd.array();
    Eigen::LLT<Matrix> llt(M);
    llt.solveInPlace(rhs);
    for (int j = 0; j < n; ++j) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(qdd[j]), std::bit_cast<std::uint64_t>(rhs[j]))
          << "joint " << j << ": " << qdd[j] << " vs Eigen's " << rhs[j] << " at q = " << q.transpose();
    }
  }
}

// The fused evaluation (PlanarArm's fixed sizes up to three links) is the three calls.
TEST_P(DynamicsAlgorithms, DynamicsTermsAreMassCoriolisAndGravityBitForBit) {
  RandomStates rnd(35);
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(n);
    const Vector qd = k % 5 == 0 ? Vector(Vector::Zero(n)) : rnd.velocities(n);
    Matrix M(n, n), C(n, n), M1(n, n), C1(n, n);
    Vector g(n), g1(n);
    sut.dynamics_terms(q, qd, M, C, g);
    const PlanarArm other = GetParam().make();  // its own angle cache
    other.mass_matrix(q, M1);
    other.coriolis_matrix(q, qd, C1);
    other.gravity(q, g1);
    for (int i = 0; i < n * n; ++i) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(M.data()[i]), std::bit_cast<std::uint64_t>(M1.data()[i])) << "M[" << i << "]";
      EXPECT_EQ(std::bit_cast<std::uint64_t>(C.data()[i]), std::bit_cast<std::uint64_t>(C1.data()[i])) << "C[" << i << "]";
    }
    for (int i = 0; i < n; ++i) EXPECT_EQ(std::bit_cast<std::uint64_t>(g[i]), std::bit_cast<std::uint64_t>(g1[i]));
  }
}

// add_product (PD+'s products) is Eigen's matrix-vector product, signs of zeros included.
TEST_P(DynamicsAlgorithms, AddProductIsEigensMatrixVectorProductBitForBit) {
  RandomStates rnd(36);
  for (int k = 0; k < kSamples; ++k) {
    Matrix A(n, n);
    sut.coriolis_matrix(rnd.angles(n), k % 4 == 0 ? Vector(Vector::Zero(n)) : rnd.velocities(n), A);
    Vector x = rnd.velocities(n);
    if (k % 6 == 1) x.setConstant(-0.0);
    for (const double alpha : {1.0, -1.0}) {
      Vector mine = Vector::Zero(n);
      add_product(A, x, alpha, mine);
      Vector eigen = Vector::Zero(n);
      if (alpha > 0.0) {
        eigen.noalias() = A * x;
      } else {
        eigen.noalias() = -A * x;
      }
      Vector mine2 = mine;
      add_product(A, x, 1.0, mine2);
      Vector eigen2 = eigen;
      eigen2.noalias() += A * x;
      for (int i = 0; i < n; ++i) {
        EXPECT_EQ(std::bit_cast<std::uint64_t>(mine[i]), std::bit_cast<std::uint64_t>(eigen[i])) << i << " " << alpha;
        EXPECT_EQ(std::bit_cast<std::uint64_t>(mine2[i]), std::bit_cast<std::uint64_t>(eigen2[i])) << i << " " << alpha;
      }
    }
  }
}

TEST_P(DynamicsAlgorithms, ForwardDynamicsUndoesInverseDynamics) {
  RandomStates rnd(32);
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(n);
    const Vector qd = rnd.velocities(n);
    const Vector qdd = rnd.uniform(n, -20.0, 20.0);
    Vector u(n);
    Vector qdd_back(n);

    inverse_dynamics(sut, q, qd, qdd, u, ws);
    forward_dynamics(sut, q, qd, u, qdd_back, ws);

    EXPECT_LT((qdd_back - qdd).norm(), 1e-8 * (1.0 + qdd.norm())) << "q = " << q.transpose();
  }
}

TEST_P(DynamicsAlgorithms, ForwardDynamicsSatisfiesTheEquationOfMotion) {
  RandomStates rnd(33);
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(n);
    const Vector qd = rnd.velocities(n);
    const Vector u = rnd.uniform(n, -10.0, 10.0);
    Matrix M(n, n);
    Matrix C(n, n);
    Vector g(n);
    sut.mass_matrix(q, M);
    sut.coriolis_matrix(q, qd, C);
    sut.gravity(q, g);
    Vector qdd(n);

    forward_dynamics(sut, q, qd, u, qdd, ws);

    const Vector residual = M * qdd + C * qd + g + sut.viscous_friction().cwiseProduct(qd) -
                            sut.input_gain().cwiseProduct(u);
    EXPECT_LT(residual.norm(), 1e-9 * (1.0 + u.norm() + g.norm()));
  }
}

TEST_P(DynamicsAlgorithms, KineticEnergyIsHalfTheMassMatrixQuadraticForm) {
  RandomStates rnd(34);
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(n);
    const Vector qd = rnd.velocities(n);
    Matrix M(n, n);
    sut.mass_matrix(q, M);

    const double T = kinetic_energy(sut, q, qd, ws);

    EXPECT_NEAR(T, 0.5 * qd.dot(M * qd), 1e-13 * (1.0 + T));
    EXPECT_GE(T, 0.0);
  }
}

TEST_P(DynamicsAlgorithms, ArmAtRestWithoutInputAcceleratesOnlyUnderGravity) {
  const Vector q = RandomStates(35).angles(n);
  const Vector zero = Vector::Zero(n);
  Matrix M(n, n);
  Vector g(n);
  sut.mass_matrix(q, M);
  sut.gravity(q, g);
  Vector qdd(n);

  forward_dynamics(sut, q, zero, zero, qdd, ws);

  const Vector expected = -M.llt().solve(g);
  EXPECT_LT((qdd - expected).norm(), 1e-12 * (1.0 + expected.norm()));
  if (sut.plane() == Plane::Horizontal) {
    EXPECT_EQ(qdd, zero);
  }
}

INSTANTIATE_TEST_SUITE_P(EveryPlant, DynamicsAlgorithms, ::testing::ValuesIn(testing::all_model_cases()),
                         testing::case_name);

TEST(DynamicsWorkspace, IsSizedForTheModel) {
  const DynamicsWorkspace sut(3);

  EXPECT_EQ(sut.M.rows(), 3);
  EXPECT_EQ(sut.M.cols(), 3);
  EXPECT_EQ(sut.C.rows(), 3);
  EXPECT_EQ(sut.g.size(), 3);
  EXPECT_EQ(sut.rhs.size(), 3);
}

TEST(DynamicsWorkspace, RejectsANonPositiveSize) {
  EXPECT_THROW(DynamicsWorkspace(0), std::invalid_argument);
  EXPECT_THROW(DynamicsWorkspace(-2), std::invalid_argument);
}

}  // namespace
}  // namespace robosync::plants
