// PlanarArm: generic properties at many seeded random states (every model of plant_models.hpp),
// cross-checks against independent derivations, the seed plants' parameters, and construction
// errors.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "plant_models.hpp"
#include "robosync/plants/planar_arm.hpp"

namespace robosync::plants {
namespace {

using testing::ModelCase;
using testing::RandomStates;

constexpr int kSamples = 200;

class PlanarArmProperties : public ::testing::TestWithParam<ModelCase> {
 protected:
  PlanarArm sut = GetParam().make();
  int n = sut.dof();

  Matrix mass(const Vector& q) const {
    Matrix M(n, n);
    sut.mass_matrix(q, M);
    return M;
  }
  Matrix coriolis(const Vector& q, const Vector& qd) const {
    Matrix C(n, n);
    sut.coriolis_matrix(q, qd, C);
    return C;
  }
  Vector gravity(const Vector& q) const {
    Vector g(n);
    sut.gravity(q, g);
    return g;
  }
  /// ∂M/∂q_i by central differences.
  Matrix mass_partial(const Vector& q, int i, double eps = 1e-6) const {
    Vector qp = q;
    Vector qm = q;
    qp(i) += eps;
    qm(i) -= eps;
    return (mass(qp) - mass(qm)) / (2.0 * eps);
  }
  /// Ṁ = dM/dt along q̇ by central differences.
  Matrix mass_dot(const Vector& q, const Vector& qd, double eps = 1e-6) const {
    return (mass(q + eps * qd) - mass(q - eps * qd)) / (2.0 * eps);
  }
};

TEST_P(PlanarArmProperties, MassMatrixIsSymmetricPositiveDefinite) {
  RandomStates rnd(11);
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(n);

    const Matrix M = mass(q);

    EXPECT_EQ((M - M.transpose()).cwiseAbs().maxCoeff(), 0.0) << "q = " << q.transpose();
    const Eigen::SelfAdjointEigenSolver<Matrix> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << "q = " << q.transpose();
    EXPECT_EQ(Eigen::LLT<Matrix>(M).info(), Eigen::Success);
  }
}

TEST_P(PlanarArmProperties, MassMatrixDerivativeMinusTwiceCoriolisIsSkewSymmetric) {
  RandomStates rnd(12);
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(n);
    const Vector qd = rnd.velocities(n);

    const Matrix N = mass_dot(q, qd) - 2.0 * coriolis(q, qd);

    const double scale = mass(q).norm() * (1.0 + qd.norm());
    EXPECT_LT((N + N.transpose()).norm(), 1e-8 * scale) << "q = " << q.transpose() << ", qd = " << qd.transpose();
  }
}

TEST_P(PlanarArmProperties, CoriolisAndGravityEqualLagrangianTermsByFiniteDifferences) {
  // d/dt(∂T/∂q̇) − ∂T/∂q + ∂U/∂q − M q̈ = Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q + ∂U/∂q.
  RandomStates rnd(13);
  const double eps = 1e-6;
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(n);
    const Vector qd = rnd.velocities(n);
    Vector lagrange = mass_dot(q, qd, eps) * qd;
    for (int i = 0; i < n; ++i) {
      Vector qp = q;
      Vector qm = q;
      qp(i) += eps;
      qm(i) -= eps;
      const double dT = 0.5 * (qd.dot(mass(qp) * qd) - qd.dot(mass(qm) * qd)) / (2.0 * eps);
      const double dU = (sut.potential_energy(qp) - sut.potential_energy(qm)) / (2.0 * eps);
      lagrange(i) += -dT + dU;
    }

    const Vector model_terms = coriolis(q, qd) * qd + gravity(q);

    const double scale = 1.0 + lagrange.norm();
    EXPECT_LT((model_terms - lagrange).norm(), 1e-7 * scale) << "q = " << q.transpose() << ", qd = " << qd.transpose();
  }
}

TEST_P(PlanarArmProperties, CoriolisMatrixEqualsChristoffelSymbolsOfFiniteDifferenceMassMatrix) {
  // C_kj = Σ_i ½(∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k) q̇_i: the whole matrix, not only C q̇.
  RandomStates rnd(14);
  for (int s = 0; s < kSamples / 4; ++s) {
    const Vector q = rnd.angles(n);
    const Vector qd = rnd.velocities(n);
    std::vector<Matrix> dM;
    for (int i = 0; i < n; ++i) dM.push_back(mass_partial(q, i));
    Matrix expected = Matrix::Zero(n, n);
    for (int k = 0; k < n; ++k) {
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          expected(k, j) += 0.5 * (dM[i](k, j) + dM[j](k, i) - dM[k](i, j)) * qd(i);
        }
      }
    }

    const Matrix C = coriolis(q, qd);

    EXPECT_LT((C - expected).norm(), 1e-8 * (1.0 + expected.norm())) << "q = " << q.transpose();
  }
}

TEST_P(PlanarArmProperties, GravityIsTheGradientOfPotentialEnergy) {
  RandomStates rnd(15);
  const double eps = 1e-6;
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(n);
    Vector expected(n);
    for (int i = 0; i < n; ++i) {
      Vector qp = q;
      Vector qm = q;
      qp(i) += eps;
      qm(i) -= eps;
      expected(i) = (sut.potential_energy(qp) - sut.potential_energy(qm)) / (2.0 * eps);
    }

    const Vector g = gravity(q);

    EXPECT_LT((g - expected).norm(), 1e-7 * (1.0 + expected.norm()));
  }
}

TEST_P(PlanarArmProperties, MassMatrixMatchesKineticEnergyOfTheCentresOfMass) {
  // Independent derivation: T = Σ_i ½ m_i |ṗ_i|² + ½ I_i φ̇_i² + ½ J_m,i q̇_i², with ṗ_i from the
  // chain's geometry (ω × r of every link up to the centre of mass); then polarization.
  const std::vector<PlanarLink>& links = sut.links();
  const auto kinetic = [&](const Vector& q, const Vector& qd) {
    double T = 0.0;
    double phi = 0.0;
    double phid = 0.0;
    Vector2 joint_velocity = Vector2::Zero();  // velocity of joint i (start of link i)
    for (int i = 0; i < n; ++i) {
      const PlanarLink& L = links[static_cast<std::size_t>(i)];
      phi += q(i);
      phid += qd(i);
      const Vector2 perp(-std::sin(phi), std::cos(phi));  // ẑ × u(φ)
      const Vector2 com_velocity = joint_velocity + phid * L.com * perp;
      T += 0.5 * L.mass * com_velocity.squaredNorm() + 0.5 * L.inertia * phid * phid +
           0.5 * L.armature * qd(i) * qd(i);
      joint_velocity += phid * L.length * perp;
    }
    return T;
  };
  RandomStates rnd(16);
  for (int s = 0; s < kSamples / 4; ++s) {
    const Vector q = rnd.angles(n);
    Matrix expected(n, n);
    for (int j = 0; j < n; ++j) {
      const Vector ej = Vector::Unit(n, j);
      expected(j, j) = 2.0 * kinetic(q, ej);
      for (int k = 0; k < j; ++k) {
        const Vector ek = Vector::Unit(n, k);
        expected(j, k) = kinetic(q, ej + ek) - kinetic(q, ej) - kinetic(q, ek);
        expected(k, j) = expected(j, k);
      }
    }
    const Vector qd = rnd.velocities(n);

    const Matrix M = mass(q);

    EXPECT_LT((M - expected).norm(), 1e-12 * expected.norm()) << "q = " << q.transpose();
    EXPECT_NEAR(0.5 * qd.dot(M * qd), kinetic(q, qd), 1e-12 * (1.0 + kinetic(q, qd)));
  }
}

TEST_P(PlanarArmProperties, JacobianMatchesFiniteDifferencesOfTheEndEffector) {
  RandomStates rnd(17);
  const double eps = 1e-6;
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(n);
    TaskJacobian expected(2, n);
    for (int i = 0; i < n; ++i) {
      Vector qp = q;
      Vector qm = q;
      qp(i) += eps;
      qm(i) -= eps;
      expected.col(i) = (sut.end_effector(qp) - sut.end_effector(qm)) / (2.0 * eps);
    }
    TaskJacobian J(2, n);

    sut.jacobian(q, J);

    EXPECT_LT((J - expected).norm(), 1e-8);
  }
}

TEST_P(PlanarArmProperties, JacobianDotTimesVelocityMatchesFiniteDifferencesOfTheJacobian) {
  RandomStates rnd(18);
  const double eps = 1e-6;
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(n);
    const Vector qd = rnd.velocities(n);
    TaskJacobian Jp(2, n);
    TaskJacobian Jm(2, n);
    sut.jacobian(q + eps * qd, Jp);
    sut.jacobian(q - eps * qd, Jm);
    const Vector2 expected = (Jp - Jm) / (2.0 * eps) * qd;

    const Vector2 jdqd = sut.jacobian_dot_times_qd(q, qd);

    EXPECT_LT((jdqd - expected).norm(), 1e-7 * (1.0 + expected.norm()));
  }
}

TEST_P(PlanarArmProperties, StretchedOutArmReachesTheSumOfItsLengths) {
  double reach = 0.0;
  for (const PlanarLink& l : sut.links()) reach += l.length;

  const Vector2 x = sut.end_effector(Vector::Zero(n));

  EXPECT_NEAR(x.x(), reach, 1e-15);
  EXPECT_NEAR(x.y(), 0.0, 1e-15);
}

TEST_P(PlanarArmProperties, PotentialEnergyPointingUpIsTheWeightTimesTheHeightOfEveryCentreOfMass) {
  const Vector q = (std::numbers::pi / 2.0) * Vector::Unit(n, 0);
  double expected = 0.0;
  double base = 0.0;
  for (const PlanarLink& l : sut.links()) {
    expected += 9.81 * l.mass * (base + l.com);
    base += l.length;
  }
  if (sut.plane() == Plane::Horizontal) expected = 0.0;

  const double U = sut.potential_energy(q);

  EXPECT_NEAR(U, expected, 1e-12 * (1.0 + expected));
}

TEST_P(PlanarArmProperties, CloneComputesTheSameTerms) {
  RandomStates rnd(19);
  const Vector q = rnd.angles(n);
  const Vector qd = rnd.velocities(n);
  const auto copy = sut.clone();
  Matrix M(n, n);
  Matrix C(n, n);

  copy->mass_matrix(q, M);
  copy->coriolis_matrix(q, qd, C);

  EXPECT_EQ(copy->dof(), n);
  EXPECT_EQ(M, mass(q));
  EXPECT_EQ(C, coriolis(q, qd));
  EXPECT_EQ(copy->describe(), sut.describe());
}

TEST_P(PlanarArmProperties, KernelsFollowAJointVectorChangedInPlace) {
  // The arm reuses its link angles while q is unchanged: a q edited in place must not be stale.
  RandomStates rnd(20);
  Vector q = rnd.angles(n);
  const Vector qd = rnd.velocities(n);
  const Matrix M_before = mass(q);
  const Vector2 x_before = sut.end_effector(q);

  q(n - 1) += 0.5;
  Matrix M(n, n);
  sut.mass_matrix(q, M);
  const Vector2 x_after = sut.end_effector(q);

  const PlanarArm fresh = GetParam().make();
  Matrix M_fresh(n, n);
  fresh.mass_matrix(q, M_fresh);
  EXPECT_EQ(M, M_fresh);
  EXPECT_EQ(x_after, fresh.end_effector(q));
  EXPECT_NE(x_after, x_before);
  if (n > 1) {
    EXPECT_NE(M, M_before);
  }
  Matrix C(n, n);
  Matrix C_fresh(n, n);
  sut.coriolis_matrix(q, qd, C);
  fresh.coriolis_matrix(q, qd, C_fresh);
  EXPECT_EQ(C, C_fresh);
}

INSTANTIATE_TEST_SUITE_P(EveryPlant, PlanarArmProperties, ::testing::ValuesIn(testing::all_model_cases()),
                         testing::case_name);

// ---------------------------------------------------------------------------------------------
// Closed forms of the seeds.

TEST(SeedBScara, MatchesTheClosedFormTwoLinkEquationsOfSeedB) {
  // Seed B, eqs. (1) and (2): H θ̈ + h terms, with the rotor inertia J_m on the diagonal.
  const PlanarArm sut = make_seed_b_scara();
  const double m2 = 7.0;
  const double l1 = 0.25;
  const double l2 = 0.18;
  const double lc1 = l1 / 2.0;
  const double lc2 = l2 / 2.0;
  const double m1 = 10.0;
  const double I1 = m1 * l1 * l1 / 12.0;
  const double I2 = m2 * l2 * l2 / 12.0;
  const double Jm1 = 0.5 * 0.5 * 0.02 * 0.02;
  const double Jm2 = 0.5 * 0.3 * 0.01 * 0.01;
  RandomStates rnd(21);
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(2);
    const Vector qd = rnd.velocities(2, 5.0);
    const double c2 = std::cos(q(1));
    const double s2 = std::sin(q(1));
    const double H11 = m1 * lc1 * lc1 + I1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + I2;
    const double H12 = m2 * l1 * lc2 * c2 + m2 * lc2 * lc2 + I2;
    const double H22 = m2 * lc2 * lc2 + I2;
    const double h122 = -m2 * l1 * lc2 * s2;
    const double h211 = -h122;
    const double h112_plus_h121 = -2.0 * m2 * l1 * lc2 * s2;
    Matrix M(2, 2);
    Matrix C(2, 2);
    Vector g(2);

    sut.mass_matrix(q, M);
    sut.coriolis_matrix(q, qd, C);
    sut.gravity(q, g);

    EXPECT_NEAR(M(0, 0), H11 + Jm1, 1e-14);
    EXPECT_NEAR(M(0, 1), H12, 1e-14);
    EXPECT_NEAR(M(1, 0), H12, 1e-14);
    EXPECT_NEAR(M(1, 1), H22 + Jm2, 1e-14);
    const Vector h = C * qd;
    EXPECT_NEAR(h(0), h122 * qd(1) * qd(1) + h112_plus_h121 * qd(0) * qd(1), 1e-12);
    EXPECT_NEAR(h(1), h211 * qd(0) * qd(0), 1e-12);
    EXPECT_EQ(g, Vector::Zero(2));
  }
}

TEST(SeedBScara, HasTheParametersOfTableOne) {
  const PlanarArm sut = make_seed_b_scara();

  ASSERT_EQ(sut.dof(), 2);
  EXPECT_EQ(sut.plane(), Plane::Horizontal);
  const auto& l = sut.links();
  EXPECT_DOUBLE_EQ(l[0].mass, 10.0);
  EXPECT_DOUBLE_EQ(l[1].mass, 7.0);
  EXPECT_DOUBLE_EQ(l[0].length, 0.25);
  EXPECT_DOUBLE_EQ(l[1].length, 0.18);
  // m lc² + I = m l²/3 about the joint: 0.208 and 0.076 in the table.
  EXPECT_NEAR(l[0].mass * l[0].com * l[0].com + l[0].inertia, 0.208, 5e-4);
  EXPECT_NEAR(l[1].mass * l[1].com * l[1].com + l[1].inertia, 0.076, 5e-4);
  EXPECT_DOUBLE_EQ(l[0].armature, 1e-4);
  EXPECT_DOUBLE_EQ(l[1].armature, 1.5e-5);
  EXPECT_EQ(sut.viscous_friction(), (Vector(2) << 8.83, 2.77).finished());
  EXPECT_EQ(sut.input_gain(), (Vector(2) << 5.0, 2.0).finished());
}

TEST(SeedCRedundantArm, IsAHorizontalThreeLinkArmThatReachesTheSeedLine) {
  const PlanarArm sut = make_seed_c_redundant_arm();

  ASSERT_EQ(sut.dof(), 3);
  EXPECT_EQ(sut.plane(), Plane::Horizontal);
  EXPECT_NEAR(sut.end_effector(Vector::Zero(3)).x(), 0.70, 1e-15);
  EXPECT_EQ(sut.viscous_friction(), Vector::Zero(3));
  EXPECT_EQ(sut.input_gain(), Vector::Ones(3));
  EXPECT_DOUBLE_EQ(sut.links()[2].inertia, 1.0 * 0.15 * 0.15 / 12.0);
}

TEST(TwoLinkVerticalArm, GravityMatchesTheClosedForm) {
  const PlanarArm sut = testing::make_two_link_vertical();
  const auto& L = sut.links();
  RandomStates rnd(22);
  for (int k = 0; k < kSamples; ++k) {
    const Vector q = rnd.angles(2);
    const double c1 = std::cos(q(0));
    const double c12 = std::cos(q(0) + q(1));
    Vector g(2);

    sut.gravity(q, g);

    EXPECT_NEAR(g(0), 9.81 * ((L[0].mass * L[0].com + L[1].mass * L[0].length) * c1 + L[1].mass * L[1].com * c12),
                1e-12);
    EXPECT_NEAR(g(1), 9.81 * L[1].mass * L[1].com * c12, 1e-12);
  }
}

TEST(OneLinkArm, IsAPendulumWithoutCoriolisTerms) {
  PlanarLink link = PlanarLink::uniform_rod(0.5, 2.0);
  link.armature = 0.01;
  const PlanarArm sut({link}, Plane::Vertical, 9.81);
  const Vector q = (Vector(1) << 0.3).finished();
  const Vector qd = (Vector(1) << 4.0).finished();
  Matrix M(1, 1);
  Matrix C(1, 1);
  Vector g(1);

  sut.mass_matrix(q, M);
  sut.coriolis_matrix(q, qd, C);
  sut.gravity(q, g);

  EXPECT_NEAR(M(0, 0), 2.0 * 0.25 / 3.0 + 0.01, 1e-15);
  EXPECT_EQ(C(0, 0), 0.0);
  EXPECT_NEAR(g(0), 9.81 * 2.0 * 0.25 * std::cos(0.3), 1e-14);
}

TEST(PlanarArmDescription, NamesTheLinkCountAndThePlane) {
  const std::string text = make_seed_b_scara().describe();

  EXPECT_NE(text.find("2 links"), std::string::npos) << text;
  EXPECT_NE(text.find("horizontal"), std::string::npos) << text;
}

// ---------------------------------------------------------------------------------------------
// Construction errors.

struct BadLink {
  std::string name;
  int index;                     // 0-based link to corrupt
  void (*corrupt)(PlanarLink&);  // how
  std::string parameter;         // expected in the message
  std::string range;             // expected in the message
  friend std::ostream& operator<<(std::ostream& os, const BadLink& b) { return os << b.name; }
};

class PlanarArmConstruction : public ::testing::TestWithParam<BadLink> {};

TEST_P(PlanarArmConstruction, RejectsABadLinkNamingTheLinkTheParameterAndTheRange) {
  std::vector<PlanarLink> links(3, PlanarLink::uniform_rod(0.4, 1.0));
  GetParam().corrupt(links[static_cast<std::size_t>(GetParam().index)]);

  try {
    const PlanarArm sut(links, Plane::Vertical);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("link " + std::to_string(GetParam().index + 1) + ":"), std::string::npos) << what;
    EXPECT_NE(what.find(GetParam().parameter + " = "), std::string::npos) << what;
    EXPECT_NE(what.find(GetParam().range), std::string::npos) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(
    EveryParameter, PlanarArmConstruction,
    ::testing::Values(
        BadLink{"ZeroLength", 0, [](PlanarLink& l) { l.length = 0.0; }, "length", "> 0"},
        BadLink{"NanLength", 1, [](PlanarLink& l) { l.length = std::nan(""); }, "length", "> 0"},
        BadLink{"NegativeMass", 1, [](PlanarLink& l) { l.mass = -1.0; }, "mass", "> 0"},
        BadLink{"ComBeyondLength", 2, [](PlanarLink& l) { l.com = 0.5; }, "com", "in [0, length"},
        BadLink{"NegativeCom", 0, [](PlanarLink& l) { l.com = -0.1; }, "com", "in [0, length"},
        BadLink{"NegativeInertia", 2, [](PlanarLink& l) { l.inertia = -1e-3; }, "inertia", ">= 0"},
        BadLink{"InfiniteInertia", 0, [](PlanarLink& l) { l.inertia = INFINITY; }, "inertia", "finite"},
        BadLink{"NegativeFriction", 1, [](PlanarLink& l) { l.friction = -0.1; }, "friction", ">= 0"},
        BadLink{"NegativeArmature", 2, [](PlanarLink& l) { l.armature = -0.1; }, "armature", ">= 0"},
        BadLink{"ZeroGain", 1, [](PlanarLink& l) { l.input_gain = 0.0; }, "input_gain", "!= 0"},
        BadLink{"NanGain", 0, [](PlanarLink& l) { l.input_gain = std::nan(""); }, "input_gain", "finite"}),
    [](const ::testing::TestParamInfo<BadLink>& param) { return param.param.name; });

TEST(PlanarArmConstruction, RejectsAnArmWithoutLinks) {
  EXPECT_THROW(
      {
        try {
          const PlanarArm sut({}, Plane::Horizontal);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("at least one link"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
}

TEST(PlanarArmConstruction, RejectsNegativeOrNonFiniteGravity) {
  const std::vector<PlanarLink> links(2, PlanarLink::uniform_rod(0.4, 1.0));

  EXPECT_THROW(PlanarArm(links, Plane::Vertical, -9.81), std::invalid_argument);
  EXPECT_THROW(PlanarArm(links, Plane::Vertical, INFINITY), std::invalid_argument);
  EXPECT_NO_THROW(PlanarArm(links, Plane::Vertical, 0.0));
}

}  // namespace
}  // namespace robosync::plants
