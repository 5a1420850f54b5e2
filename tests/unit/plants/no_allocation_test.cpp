// The real-time kernels allocate nothing once their model, workspace and simulator exist.
//
// This file is its own test executable (plants_no_allocation_test) because it links the shared
// allocation counter, which replaces the global allocation functions.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <utility>

#include "plant_models.hpp"
#include "robosync/plants/simulator.hpp"

#include "support/allocation_counter.hpp"

namespace robosync::plants {
namespace {

using testing::ModelCase;
using testing::RandomStates;

/// Counts the heap allocations (operator new or malloc) made while `f` runs.
template <class F>
long allocations_of(F&& f) {
  const long before = robosync::testing::allocation_count();
  f();
  return robosync::testing::allocation_count() - before;
}

TEST(AllocationCounter, SeesOperatorNewAndEigenAllocations) {
  // Guard against a counter that silently counts nothing.
  const long allocations = allocations_of([] {
    void* volatile raw = ::operator new(32);  // a call, not a new-expression: cannot be elided
    ::operator delete(raw);
    const Vector v = Vector::Ones(64);
    EXPECT_EQ(v.sum(), 64.0);
  });

  EXPECT_GE(allocations, 2);  // operator new, and malloc for the Eigen vector
}

class KernelsOnEveryPlant : public ::testing::TestWithParam<ModelCase> {
 protected:
  PlanarArm sut = GetParam().make();
  int n = sut.dof();
};

TEST_P(KernelsOnEveryPlant, AllocateNothing) {
  RandomStates rnd(61);
  const Vector q = rnd.angles(n);
  const Vector qd = rnd.velocities(n);
  const Vector u = rnd.uniform(n, -1.0, 1.0);
  Matrix M(n, n);
  Matrix C(n, n);
  Vector g(n);
  Vector qdd(n);
  Vector u_back(n);
  TaskJacobian J(2, n);
  DynamicsWorkspace ws(n);
  double sink = 0.0;

  const long allocations = allocations_of([&] {
    for (int k = 0; k < 10; ++k) {
      sut.mass_matrix(q, M);
      sut.coriolis_matrix(q, qd, C);
      sut.gravity(q, g);
      sink += sut.potential_energy(q);
      sink += sut.end_effector(q).x();
      sut.jacobian(q, J);
      sink += sut.jacobian_dot_times_qd(q, qd).y();
      forward_dynamics(sut, q, qd, u, qdd, ws);
      inverse_dynamics(sut, q, qd, qdd, u_back, ws);
      sink += kinetic_energy(sut, q, qd, ws);
    }
  });

  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST_P(KernelsOnEveryPlant, SimulatorAdvanceAllocatesNothing) {
  RandomStates rnd(62);
  PlantSimulator sim(std::make_unique<PlanarArm>(sut), {rnd.angles(n), rnd.velocities(n)}, 4);
  const Vector u = rnd.uniform(n, -1.0, 1.0);
  double sink = 0.0;

  const long allocations = allocations_of([&] {
    for (int k = 0; k < 100; ++k) {
      sim.advance(u, 1e-3);
      sink += sim.energy() + sim.acceleration()(0);
    }
  });

  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

INSTANTIATE_TEST_SUITE_P(EveryPlant, KernelsOnEveryPlant, ::testing::ValuesIn(testing::all_model_cases()),
                         testing::case_name);

TEST(KernelsOnALargeArm, AllocateNothingForTwelveLinks) {
  // Larger than Eigen's small-size paths (blocked LLT starts at 128, but GEMV/TRSV paths differ).
  std::vector<PlanarLink> links(12, PlanarLink::uniform_rod(0.2, 1.0));
  const PlanarArm sut(links, Plane::Vertical);
  RandomStates rnd(63);
  const Vector q = rnd.angles(12);
  const Vector qd = rnd.velocities(12);
  const Vector u = rnd.uniform(12, -1.0, 1.0);
  Vector qdd(12);
  DynamicsWorkspace ws(12);

  const long allocations = allocations_of([&] { forward_dynamics(sut, q, qd, u, qdd, ws); });

  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace robosync::plants
