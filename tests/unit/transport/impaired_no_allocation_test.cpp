// The impairment layer holds and releases samples in the control loop without allocating once
// warmed up: its rings are preallocated and warm_up() sizes the held copies.

#include <gtest/gtest.h>

#include "robosync/transport/impaired_transport.hpp"
#include "robosync/transport/sim_transport.hpp"
#include "support/allocation_counter.hpp"

namespace robosync::transport {
namespace {

TEST(ImpairedTransport, AllocatesNothingInTheLoopOnceWarmedUp) {
  SimNetwork net(1, 0.1);  // ideal links: the layer does all the impairing
  auto a = net.connect("a", {"b"});
  auto b = net.connect("b", {"a"});
  ManualClock clock;
  InboundImpairment c;
  c.peers = {LinkImpairment{0.005, 0.003, 0.1, true}};
  c.desired = LinkImpairment{0.002, 0.001, 0.05, false};
  c.capacity = held_capacity(c.peers[0], 0.001);
  c.offline = {{1'500'000'000, 1'700'000'000}};
  ImpairedTransport sut(*b, clock, c);

  StateMessage sa, got;
  sa.robot_id = "a";
  sa.q = sa.qd = sa.qdd = Eigen::VectorXd::Zero(2);
  DesiredMessage d, got_d;
  d.q = d.qd = d.qdd = Eigen::VectorXd::Zero(2);
  got.q = got.qd = got.qdd = Eigen::VectorXd::Zero(2);
  got.robot_id.reserve(64);
  got_d = d;
  auto period = [&](long k) {
    const TimeNs now = k * 1'000'000;
    clock.set(now);
    sa.sequence = static_cast<std::uint64_t>(k + 1);
    sa.source_time = now;
    a->publish_state(sa);
    d.sequence = static_cast<std::uint64_t>(k + 1);
    d.source_time = now;
    net.coordinator().publish_desired(d);
    net.deliver_until(now);
    (void)sut.latest_peer_state(0, got);
    (void)sut.latest_desired(got_d);
    sut.publish_state(got);
  };
  for (long k = 0; k < 5; ++k) period(k);
  sut.warm_up(sa, d);
  for (long k = 5; k < 500; ++k) period(k);

  const long before = robosync::testing::allocation_count();
  for (long k = 500; k < 3000; ++k) period(k);  // the dropout window included
  EXPECT_EQ(robosync::testing::allocation_count() - before, 0);
  EXPECT_GT(sut.link_stats(0).delivered, 2000U);
  EXPECT_EQ(sut.link_stats(0).overflow, 0U);
}

}  // namespace
}  // namespace robosync::transport
