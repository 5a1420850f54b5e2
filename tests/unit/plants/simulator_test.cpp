// PlantSimulator: RK4 accuracy and order, energy behaviour, zero-order hold and substeps, the
// acceleration it reports, and construction errors.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "plant_models.hpp"
#include "robosync/plants/simulator.hpp"

namespace robosync::plants {
namespace {

using testing::ModelCase;
using testing::RandomStates;

std::string scientific(double x) {
  std::ostringstream os;
  os << std::scientific << std::setprecision(3) << x;
  return os.str();
}

std::unique_ptr<RigidBodyModel> own(const PlanarArm& arm) { return std::make_unique<PlanarArm>(arm); }

/// Energy drift with no input, h = 1 ms over `seconds`: max_t |E(t) − E(0)| relative to the
/// largest kinetic energy along the run (the energy actually exchanged; E itself can be near zero
/// or negative under gravity, so it is no scale).
double energy_drift(const PlanarArm& arm, const JointState& start, double seconds) {
  PlantSimulator sim(own(arm), start);
  DynamicsWorkspace ws(arm.dof());
  const Vector u = Vector::Zero(arm.dof());
  const double e0 = sim.energy();
  double drift = 0.0;
  double t_max = kinetic_energy(arm, start.q, start.qd, ws);
  const int steps = static_cast<int>(std::lround(seconds / 1e-3));
  for (int k = 0; k < steps; ++k) {
    sim.advance(u, 1e-3);
    drift = std::max(drift, std::abs(sim.energy() - e0));
    t_max = std::max(t_max, kinetic_energy(arm, sim.state().q, sim.state().qd, ws));
  }
  return drift / t_max;
}

JointState random_state(int n, unsigned seed, double speed = 2.0) {
  RandomStates rnd(seed);
  return {rnd.angles(n), rnd.velocities(n, speed)};
}

class SimulatorOnEveryPlant : public ::testing::TestWithParam<ModelCase> {
 protected:
  PlanarArm arm = GetParam().make();
  int n = arm.dof();
};

// Bounds measured on this code (GCC 12, x86-64, RelWithDebInfo), 3 s, three random starts each;
// the drift is RK4's truncation error (halving h divides it by ~15). Without gravity the arms
// coast at a few rad/s: worst 2.8e-10 (seed-C arm). Under gravity the random starts fall and the
// light distal links whip up to ~100 rad/s: worst 1.0e-6 (5-link arm), 3.6e-7 (seed-C arm).
constexpr double kEnergyDriftBoundHorizontal = 1e-9;
constexpr double kEnergyDriftBoundVertical = 4e-6;

TEST_P(SimulatorOnEveryPlant, ConservesEnergyWithoutInputOrFrictionInAHorizontalPlane) {
  const PlanarArm sut = testing::in_plane(testing::without_friction(arm), Plane::Horizontal);
  for (unsigned seed : {44U, 45U, 46U}) {
    const double drift = energy_drift(sut, random_state(n, seed), 3.0);

    RecordProperty("drift_seed_" + std::to_string(seed), scientific(drift));
    EXPECT_LT(drift, kEnergyDriftBoundHorizontal) << "seed " << seed;
  }
}

TEST_P(SimulatorOnEveryPlant, ConservesEnergyWithoutInputOrFrictionUnderGravity) {
  const PlanarArm sut = testing::in_plane(testing::without_friction(arm), Plane::Vertical);
  for (unsigned seed : {44U, 45U, 46U}) {
    const double drift = energy_drift(sut, random_state(n, seed), 3.0);

    RecordProperty("drift_seed_" + std::to_string(seed), scientific(drift));
    EXPECT_LT(drift, kEnergyDriftBoundVertical) << "seed " << seed;
  }
}

TEST_P(SimulatorOnEveryPlant, EnergyNeverIncreasesWithFrictionAndNoInput) {
  std::vector<PlanarLink> links = arm.links();
  for (PlanarLink& l : links) l.friction = std::max(l.friction, 0.2);
  PlantSimulator sut(std::make_unique<PlanarArm>(links, arm.plane()), random_state(n, 47));
  const Vector u = Vector::Zero(n);
  double previous = sut.energy();
  const double scale = std::abs(previous) + 1.0;

  for (int k = 0; k < 3000; ++k) {
    sut.advance(u, 1e-3);
    const double e = sut.energy();
    ASSERT_LE(e, previous + 1e-12 * scale) << "step " << k;
    previous = e;
  }
}

TEST_P(SimulatorOnEveryPlant, HalvingTheStepDividesTheErrorBySixteen) {
  // Constant input, friction and gravity as modelled; error at t = 0.5 s against an h = 0.1 ms
  // run. Measured ratios 15.5 (2-link vertical) to 17.0 (SCARA).
  const JointState start = random_state(n, 48, 1.0);
  const Vector u = RandomStates(49).uniform(n, -0.2, 0.2);
  const auto run = [&](double h) {
    PlantSimulator sim(own(arm), start);
    const int steps = static_cast<int>(std::lround(0.5 / h));
    for (int k = 0; k < steps; ++k) sim.advance(u, h);
    Vector x(2 * n);
    x << sim.state().q, sim.state().qd;
    return x;
  };
  const Vector reference = run(1e-4);

  const double coarse = (run(4e-3) - reference).norm();
  const double fine = (run(2e-3) - reference).norm();

  const double ratio = coarse / fine;
  RecordProperty("ratio", scientific(ratio));
  EXPECT_GT(ratio, 14.0) << "errors " << coarse << " " << fine;
  EXPECT_LT(ratio, 18.0) << "errors " << coarse << " " << fine;
}

TEST_P(SimulatorOnEveryPlant, SubstepsAreBitIdenticalToRepeatedSingleSteps) {
  const JointState start = random_state(n, 50);
  const Vector u = RandomStates(51).uniform(n, -2.0, 2.0);
  PlantSimulator sut(own(arm), start, 4);
  PlantSimulator single(own(arm), start, 1);

  for (int k = 0; k < 50; ++k) {
    sut.advance(u, 4e-3);
    for (int i = 0; i < 4; ++i) single.advance(u, 1e-3);
  }

  EXPECT_EQ(sut.substeps(), 4);
  EXPECT_EQ(sut.state().q, single.state().q);
  EXPECT_EQ(sut.state().qd, single.state().qd);
  EXPECT_EQ(sut.acceleration(), single.acceleration());
}

TEST_P(SimulatorOnEveryPlant, AccelerationBeforeTheFirstAdvanceIsFreeMotionAtTheInitialState) {
  const JointState start = random_state(n, 52);
  DynamicsWorkspace ws(n);
  Vector expected(n);
  forward_dynamics(arm, start.q, start.qd, Vector::Zero(n), expected, ws);

  const PlantSimulator sut(own(arm), start);

  EXPECT_EQ(sut.acceleration(), expected);
  EXPECT_EQ(sut.state().q, start.q);
}

TEST_P(SimulatorOnEveryPlant, AccelerationAfterAnAdvanceIsForwardDynamicsAtTheNewStateUnderTheHeldInput) {
  PlantSimulator sut(own(arm), random_state(n, 53), 2);
  const Vector u = RandomStates(54).uniform(n, -3.0, 3.0);

  sut.advance(u, 1e-3);

  DynamicsWorkspace ws(n);
  Vector expected(n);
  forward_dynamics(arm, sut.state().q, sut.state().qd, u, expected, ws);
  EXPECT_EQ(sut.acceleration(), expected);
}

TEST_P(SimulatorOnEveryPlant, SetStateReplacesTheStateAndItsAcceleration) {
  PlantSimulator sut(own(arm), random_state(n, 55));
  const JointState other = random_state(n, 56);
  DynamicsWorkspace ws(n);
  Vector expected(n);
  forward_dynamics(arm, other.q, other.qd, Vector::Zero(n), expected, ws);

  sut.set_state(other);

  EXPECT_EQ(sut.state().q, other.q);
  EXPECT_EQ(sut.state().qd, other.qd);
  EXPECT_EQ(sut.acceleration(), expected);
}

TEST_P(SimulatorOnEveryPlant, EnergyIsKineticPlusPotential) {
  const JointState start = random_state(n, 57);
  DynamicsWorkspace ws(n);

  PlantSimulator sut(own(arm), start);

  EXPECT_DOUBLE_EQ(sut.energy(), kinetic_energy(arm, start.q, start.qd, ws) + arm.potential_energy(start.q));
}

INSTANTIATE_TEST_SUITE_P(EveryPlant, SimulatorOnEveryPlant, ::testing::ValuesIn(testing::all_model_cases()),
                         testing::case_name);

// ---------------------------------------------------------------------------------------------
// Known solutions.

TEST(PlantSimulator, ConstantTorqueOnAFrictionlessRotorIsIntegratedExactly) {
  // J q̈ = k u: q(t) = q0 + q̇0 t + ½ (k u / J) t², a polynomial RK4 integrates exactly.
  PlanarLink link = PlanarLink::uniform_rod(0.5, 2.0);
  link.input_gain = 3.0;
  const double J = 2.0 * 0.25 / 3.0;
  const Vector u = (Vector(1) << 0.7).finished();
  PlantSimulator sut(std::make_unique<PlanarArm>(std::vector<PlanarLink>{link}, Plane::Horizontal),
                     {(Vector(1) << 0.1).finished(), (Vector(1) << -0.4).finished()});

  for (int k = 0; k < 1000; ++k) sut.advance(u, 1e-3);

  const double a = 3.0 * 0.7 / J;
  EXPECT_NEAR(sut.state().q(0), 0.1 - 0.4 + 0.5 * a, 1e-12);
  EXPECT_NEAR(sut.state().qd(0), -0.4 + a, 1e-12);
  EXPECT_NEAR(sut.acceleration()(0), a, 1e-12);
}

TEST(PlantSimulator, ConstantTorqueAgainstViscousFrictionApproachesTheTerminalSpeed) {
  // J v̇ = k u − B v: v(t) = v∞ (1 − e^{−B t / J}), v∞ = k u / B.
  PlanarLink link = PlanarLink::uniform_rod(0.4, 1.5);
  link.friction = 0.6;
  link.armature = 0.02;
  const double J = 1.5 * 0.16 / 3.0 + 0.02;
  const Vector u = (Vector(1) << 2.0).finished();
  PlantSimulator sut(std::make_unique<PlanarArm>(std::vector<PlanarLink>{link}, Plane::Horizontal),
                     {Vector::Zero(1), Vector::Zero(1)}, 5);

  for (int k = 0; k < 500; ++k) sut.advance(u, 2e-3);

  const double v_inf = 2.0 / 0.6;
  const double tau = J / 0.6;
  EXPECT_NEAR(sut.state().qd(0), v_inf * (1.0 - std::exp(-1.0 / tau)), 1e-11);
  EXPECT_NEAR(sut.state().q(0), v_inf * (1.0 - tau * (1.0 - std::exp(-1.0 / tau))), 1e-11);
}

// ---------------------------------------------------------------------------------------------
// Construction errors.

TEST(PlantSimulatorConstruction, RejectsANullModel) {
  try {
    const PlantSimulator sut(nullptr, {Vector::Zero(2), Vector::Zero(2)});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("model is null"), std::string::npos) << e.what();
  }
}

TEST(PlantSimulatorConstruction, RejectsAStateOfTheWrongSize) {
  try {
    const PlantSimulator sut(own(make_seed_c_redundant_arm()), {Vector::Zero(2), Vector::Zero(3)});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("q of size 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3 degrees of freedom"), std::string::npos) << e.what();
  }
}

TEST(PlantSimulatorConstruction, RejectsANonFiniteState) {
  Vector q = Vector::Zero(2);
  q(1) = std::numeric_limits<double>::quiet_NaN();

  EXPECT_THROW(PlantSimulator(own(make_seed_b_scara()), {q, Vector::Zero(2)}), std::invalid_argument);
  EXPECT_THROW(PlantSimulator(own(make_seed_b_scara()), {Vector::Zero(2), Vector::Constant(2, INFINITY)}),
               std::invalid_argument);
}

TEST(PlantSimulatorConstruction, RejectsFewerThanOneSubstep) {
  try {
    const PlantSimulator sut(own(make_seed_b_scara()), {Vector::Zero(2), Vector::Zero(2)}, 0);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("substeps = 0"), std::string::npos) << e.what();
  }
}

TEST(PlantSimulatorConstruction, SetStateRejectsAStateOfTheWrongSize) {
  PlantSimulator sut(own(make_seed_b_scara()), {Vector::Zero(2), Vector::Zero(2)});

  EXPECT_THROW(sut.set_state({Vector::Zero(3), Vector::Zero(3)}), std::invalid_argument);
  EXPECT_EQ(sut.state().q, Vector::Zero(2));
}

}  // namespace
}  // namespace robosync::plants
