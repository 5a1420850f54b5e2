// The real-time kernels allocate nothing once their model, workspace and simulator exist.
//
// This file is its own test executable (plants_no_allocation_test) because it replaces the global
// operator new and interposes malloc/calloc/realloc (glibc: forwarding to __libc_malloc & co.):
// Eigen allocates with std::malloc, not operator new, so counting only operator new would miss
// an Eigen temporary. Counting is switched on only around the code under test.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <utility>
#include <cstdlib>
#include <new>

#include "plant_models.hpp"
#include "robosync/plants/simulator.hpp"

// Our operator delete frees what our operator new got from malloc; GCC cannot see the pairing.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

extern "C" {
void* __libc_malloc(std::size_t size);  // NOLINT(bugprone-reserved-identifier)
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
}

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_new_calls{0};
std::atomic<long> g_malloc_calls{0};

void count_new() {
  if (g_counting.load(std::memory_order_relaxed)) g_new_calls.fetch_add(1, std::memory_order_relaxed);
}
void count_malloc() {
  if (g_counting.load(std::memory_order_relaxed)) g_malloc_calls.fetch_add(1, std::memory_order_relaxed);
}
void* checked(void* p) {
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  count_malloc();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  count_malloc();
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, std::size_t size) {
  count_malloc();
  return __libc_realloc(ptr, size);
}
}

void* operator new(std::size_t size) {
  count_new();
  return checked(std::malloc(size == 0 ? 1 : size));
}
void* operator new[](std::size_t size) {
  count_new();
  return checked(std::malloc(size == 0 ? 1 : size));
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  count_new();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  count_new();
  return std::malloc(size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace robosync::plants {
namespace {

using testing::ModelCase;
using testing::RandomStates;

/// Counts the heap allocations of `f` (operator new and malloc separately).
template <class F>
std::pair<long, long> allocations_of(F&& f) {
  g_new_calls = 0;
  g_malloc_calls = 0;
  g_counting = true;
  f();
  g_counting = false;
  return {g_new_calls.load(), g_malloc_calls.load()};
}

TEST(AllocationCounter, SeesOperatorNewAndEigenAllocations) {
  // Guard against a counter that silently counts nothing.
  const auto [news, mallocs] = allocations_of([] {
    void* volatile raw = ::operator new(32);  // a call, not a new-expression: cannot be elided
    ::operator delete(raw);
    const Vector v = Vector::Ones(64);
    EXPECT_EQ(v.sum(), 64.0);
  });

  EXPECT_GE(news, 1);
  EXPECT_GE(mallocs, 2);  // one under operator new, one for the Eigen vector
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

  const auto [news, mallocs] = allocations_of([&] {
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

  EXPECT_EQ(news, 0);
  EXPECT_EQ(mallocs, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST_P(KernelsOnEveryPlant, SimulatorAdvanceAllocatesNothing) {
  RandomStates rnd(62);
  PlantSimulator sim(std::make_unique<PlanarArm>(sut), {rnd.angles(n), rnd.velocities(n)}, 4);
  const Vector u = rnd.uniform(n, -1.0, 1.0);
  double sink = 0.0;

  const auto [news, mallocs] = allocations_of([&] {
    for (int k = 0; k < 100; ++k) {
      sim.advance(u, 1e-3);
      sink += sim.energy() + sim.acceleration()(0);
    }
  });

  EXPECT_EQ(news, 0);
  EXPECT_EQ(mallocs, 0);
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

  const auto [news, mallocs] = allocations_of([&] { forward_dynamics(sut, q, qd, u, qdd, ws); });

  EXPECT_EQ(news + mallocs, 0);
}

}  // namespace
}  // namespace robosync::plants
