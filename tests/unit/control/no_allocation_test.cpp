// The control step never allocates: every operator new and malloc in this executable is counted,
// and the count must not move across trajectory evaluation, reference building and PdPlusController::update
// (its own executable, because it replaces the global operator new).

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <new>
#include <span>
#include <string>
#include <vector>

#include "robosync/control/coupling.hpp"
#include "robosync/control/pd_plus.hpp"
#include "robosync/control/trajectory.hpp"
#include "robosync/plants/planar_arm.hpp"

// Our operator delete frees what our operator new got from malloc; GCC cannot see the pairing.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

// Eigen allocates with std::malloc, not operator new: interpose malloc/calloc/realloc too
// (glibc: forward to __libc_malloc & co.), so an Eigen temporary is counted as well.
extern "C" {
void* __libc_malloc(std::size_t size);  // NOLINT(bugprone-reserved-identifier)
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
}

namespace {
std::atomic<long> g_allocations{0};
void count() { g_allocations.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* ptr, std::size_t size) {
  count();
  return __libc_realloc(ptr, size);
}
}

void* operator new(std::size_t size) {
  count();
  if (void* p = __libc_malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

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
  const long before = g_allocations.load();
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
  const long after = g_allocations.load();

  // Assert
  EXPECT_EQ(status, ControlStatus::Ok);
  EXPECT_EQ(after - before, 0) << "allocations in the control step";
}

TEST(AllocationCounter, SeesOperatorNewAndEigenTemporaries) {
  long before = g_allocations.load();
  std::vector<int> v;
  v.resize(static_cast<std::size_t>(before % 7 + 100));
  EXPECT_GE(g_allocations.load() - before, 1);
  EXPECT_GE(v.size(), 100u);
  const Eigen::MatrixXd a = Eigen::MatrixXd::Ones(8, 8);
  before = g_allocations.load();
  const Eigen::MatrixXd b = a * a;  // a heap temporary through Eigen's aligned malloc
  EXPECT_GE(g_allocations.load() - before, 1);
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
