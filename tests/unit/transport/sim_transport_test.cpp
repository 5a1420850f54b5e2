#include <gtest/gtest.h>

#include <cmath>

#include "robosync/transport/sim_transport.hpp"

namespace robosync::transport {
namespace {

constexpr TimeNs kMs = 1'000'000;

StateMessage state(const std::string& id, std::uint64_t seq, TimeNs t) {
  StateMessage m;
  m.robot_id = id;
  m.sequence = seq;
  m.source_time = t;
  m.q = Eigen::VectorXd::Constant(2, static_cast<double>(seq));
  m.qd = Eigen::VectorXd::Zero(2);
  m.qdd = Eigen::VectorXd::Zero(2);
  return m;
}

/// Two robots a and b that see each other; a publishes one sample per ms for `n` ms and the
/// sequence numbers b finds in its mailbox each ms are returned (0: nothing yet).
std::vector<std::uint64_t> run_pair(SimNetwork& net, Transport& a, Transport& b, int n) {
  std::vector<std::uint64_t> seen;
  StateMessage got;
  for (int k = 0; k < n; ++k) {
    const TimeNs t = k * kMs;
    net.deliver_until(t);
    seen.push_back(b.latest_peer_state(0, got) ? got.sequence : 0);
    a.publish_state(state("a", static_cast<std::uint64_t>(k + 1), t));
  }
  return seen;
}

TEST(SimNetwork, ASampleBecomesVisibleWhenItsDelayHasPassed) {
  SimNetwork sut(1, 1.0, LinkImpairment{0.005, 0.0, 0.0, false});
  auto a = sut.connect("a", {"b"});
  auto b = sut.connect("b", {"a"});
  a->publish_state(state("a", 1, 0));
  StateMessage got;

  sut.deliver_until(4 * kMs);
  EXPECT_FALSE(b->latest_peer_state(0, got));
  sut.deliver_until(5 * kMs);
  ASSERT_TRUE(b->latest_peer_state(0, got));
  EXPECT_EQ(got.sequence, 1U);
  EXPECT_EQ(got.robot_id, "a");
  EXPECT_EQ(got.q, Eigen::VectorXd::Constant(2, 1.0));
}

// Routes are made as robots connect (O(degree) each): whichever connects first, a sample goes
// exactly to the robots that list its sender, into the slot they list it in, and nowhere else.
TEST(SimNetwork, ASampleReachesExactlyTheRobotsThatListItsSenderWhateverOrderTheyConnectIn) {
  SimNetwork sut(1, 1.0);
  auto c = sut.connect("c", {"a", "b"});  // listens before its senders exist
  auto a = sut.connect("a", {"b"});       // c, b and d list a; a lists b
  auto b = sut.connect("b", {"c", "a"});
  auto d = sut.connect("d", {"a"});       // a later listener of a; nobody lists d
  a->publish_state(state("a", 7, 0));
  b->publish_state(state("b", 8, 0));
  d->publish_state(state("d", 9, 0));
  sut.deliver_until(1 * kMs);
  StateMessage got;
  ASSERT_TRUE(c->latest_peer_state(0, got));
  EXPECT_EQ(got.robot_id, "a");
  ASSERT_TRUE(c->latest_peer_state(1, got));
  EXPECT_EQ(got.robot_id, "b");
  ASSERT_TRUE(a->latest_peer_state(0, got));
  EXPECT_EQ(got.robot_id, "b");
  EXPECT_FALSE(b->latest_peer_state(0, got)) << "c published nothing";
  ASSERT_TRUE(b->latest_peer_state(1, got));
  EXPECT_EQ(got.robot_id, "a");
  ASSERT_TRUE(d->latest_peer_state(0, got));
  EXPECT_EQ(got.sequence, 7U);
  EXPECT_EQ(sut.stats("a", "c").sent, 1U);
  EXPECT_EQ(sut.stats("a", "b").sent, 1U);
  EXPECT_EQ(sut.stats("a", "d").sent, 1U);
  EXPECT_EQ(sut.stats("b", "d").sent, 0U) << "d does not list b";
  EXPECT_EQ(sut.stats("d", "a").sent, 0U) << "nobody lists d";
}

TEST(SimNetwork, WithoutDelayASampleIsSeenAtTheNextDelivery) {
  SimNetwork sut(1, 1.0);
  auto a = sut.connect("a", {"b"});
  auto b = sut.connect("b", {"a"});

  const auto seen = run_pair(sut, *a, *b, 5);

  EXPECT_EQ(seen, (std::vector<std::uint64_t>{0, 1, 2, 3, 4}));
}

TEST(SimNetwork, LossMatchesItsProbability) {
  SimNetwork sut(42, 1.0, LinkImpairment{0.0, 0.0, 0.2, false});
  auto a = sut.connect("a", {"b"});
  auto b = sut.connect("b", {"a"});
  constexpr int n = 20000;

  run_pair(sut, *a, *b, n);
  const auto st = sut.stats("a", "b");

  EXPECT_EQ(st.sent, static_cast<std::uint64_t>(n));
  const double rate = static_cast<double>(st.lost) / n;
  const double sigma = std::sqrt(0.2 * 0.8 / n);
  EXPECT_NEAR(rate, 0.2, 4 * sigma);
  EXPECT_EQ(st.lost + st.delivered, st.sent - 1);  // the last one is still in flight
}

TEST(SimNetwork, WithoutReorderingTheMailboxNeverGoesBackwards) {
  SimNetwork sut(3, 1.0, LinkImpairment{0.002, 0.010, 0.0, false});
  auto a = sut.connect("a", {"b"});
  auto b = sut.connect("b", {"a"});

  const auto seen = run_pair(sut, *a, *b, 2000);

  for (std::size_t k = 1; k < seen.size(); ++k) ASSERT_GE(seen[k], seen[k - 1]) << "at " << k;
}

TEST(SimNetwork, WithReorderingAnOlderSampleCanArriveAfterANewerOne) {
  SimNetwork sut(3, 1.0, LinkImpairment{0.002, 0.010, 0.0, true});
  auto a = sut.connect("a", {"b"});
  auto b = sut.connect("b", {"a"});

  const auto seen = run_pair(sut, *a, *b, 2000);

  int backwards = 0;
  for (std::size_t k = 1; k < seen.size(); ++k) backwards += seen[k] < seen[k - 1] ? 1 : 0;
  EXPECT_GT(backwards, 0);
}

TEST(SimNetwork, JitterKeepsTheDelayWithinItsBounds) {
  SimNetwork sut(5, 1.0, LinkImpairment{0.003, 0.004, 0.0, true});
  auto a = sut.connect("a", {"b"});
  auto b = sut.connect("b", {"a"});
  StateMessage got;
  std::uint64_t last_seen = 0;
  TimeNs min_delay = 1'000'000'000;
  TimeNs max_delay = 0;
  constexpr TimeNs tick = kMs / 10;  // deliver every 0.1 ms to resolve each arrival finely

  for (int k = 0; k < 30000; ++k) {
    const TimeNs t = k * tick;
    sut.deliver_until(t);
    if (b->latest_peer_state(0, got) && got.sequence != last_seen) {
      last_seen = got.sequence;
      min_delay = std::min(min_delay, t - got.source_time);
      max_delay = std::max(max_delay, t - got.source_time);
    }
    if (k % 10 == 0) a->publish_state(state("a", static_cast<std::uint64_t>(k / 10 + 1), t));
  }
  EXPECT_GE(min_delay, 3 * kMs);
  EXPECT_LE(max_delay, 7 * kMs + tick);
  EXPECT_GT(max_delay - min_delay, 3 * kMs);  // the jitter is really drawn over its range
}

TEST(SimNetwork, TheSameSeedGivesTheSameHistoryAndAnotherSeedAnother) {
  auto history = [](std::uint64_t seed) {
    SimNetwork net(seed, 1.0, LinkImpairment{0.001, 0.005, 0.3, true});
    auto a = net.connect("a", {"b"});
    auto b = net.connect("b", {"a"});
    return run_pair(net, *a, *b, 3000);
  };
  EXPECT_EQ(history(11), history(11));
  EXPECT_NE(history(11), history(12));
}

TEST(SimNetwork, ChangingOneLinkLeavesTheOtherLinksDrawsAlone) {
  auto history_c = [](double loss_ab) {
    SimNetwork net(9, 1.0, LinkImpairment{0.001, 0.003, 0.1, false});
    net.set_link("a", "b", LinkImpairment{0.0, 0.0, loss_ab, false});
    auto a = net.connect("a", {"b", "c"});
    auto b = net.connect("b", {"a"});
    auto c = net.connect("c", {"a"});
    std::vector<std::uint64_t> seen;
    StateMessage got;
    for (int k = 0; k < 2000; ++k) {
      net.deliver_until(k * kMs);
      seen.push_back(c->latest_peer_state(0, got) ? got.sequence : 0);
      a->publish_state(state("a", static_cast<std::uint64_t>(k + 1), k * kMs));
    }
    return seen;
  };
  EXPECT_EQ(history_c(0.0), history_c(0.9));
}

TEST(SimNetwork, AnOfflineRobotNeitherSendsNorReceives) {
  SimNetwork sut(1, 1.0);
  auto a = sut.connect("a", {"b"});
  auto b = sut.connect("b", {"a"});
  StateMessage got;
  sut.set_offline("a", true);

  a->publish_state(state("a", 1, 0));
  b->publish_state(state("b", 1, 0));
  sut.deliver_until(kMs);

  EXPECT_FALSE(b->latest_peer_state(0, got));
  EXPECT_FALSE(a->latest_peer_state(0, got));
  EXPECT_EQ(sut.stats("a", "b").dropped_offline, 1U);
  EXPECT_EQ(sut.stats("b", "a").dropped_offline, 1U);
}

TEST(SimNetwork, APeerIsUpFromItsFirstSampleAndDownAfterTheLease) {
  SimNetwork sut(1, 0.010);
  auto a = sut.connect("a", {"b"});
  auto b = sut.connect("b", {"a"});
  PeerEvent ev;

  for (int k = 0; k < 5; ++k) {
    sut.deliver_until(k * kMs);
    a->publish_state(state("a", static_cast<std::uint64_t>(k + 1), k * kMs));
  }
  ASSERT_TRUE(b->poll_peer_event(ev));
  EXPECT_EQ(ev.kind, PeerEventKind::Up);
  EXPECT_EQ(ev.time, 1 * kMs);
  EXPECT_FALSE(b->poll_peer_event(ev));

  // a stops publishing after t = 4 ms; that last sample arrived at 4 ms (seen at 5 ms).
  for (int k = 5; k <= 30; ++k) sut.deliver_until(k * kMs);
  ASSERT_TRUE(b->poll_peer_event(ev));
  EXPECT_EQ(ev.kind, PeerEventKind::Down);
  EXPECT_EQ(ev.time, 15 * kMs);  // first instant with more than 10 ms since the last arrival
  EXPECT_FALSE(b->poll_peer_event(ev));
}

TEST(SimNetwork, TheCoordinatorReachesEveryRobot) {
  SimNetwork sut(1, 1.0);
  auto a = sut.connect("a", {});
  auto b = sut.connect("b", {});
  DesiredMessage d;
  d.sequence = 7;
  d.q = Eigen::VectorXd::Ones(2);

  sut.coordinator().publish_desired(d);
  sut.deliver_until(0);

  DesiredMessage got;
  ASSERT_TRUE(a->latest_desired(got));
  EXPECT_EQ(got.sequence, 7U);
  ASSERT_TRUE(b->latest_desired(got));
  EXPECT_EQ(got.q, Eigen::VectorXd::Ones(2));
}

TEST(SimNetwork, BadSettingsAreRefusedWithTheirName) {
  EXPECT_THROW(SimNetwork(1, 0.0), std::invalid_argument);
  try {
    SimNetwork net(1, 1.0);
    net.set_link("a", "b", LinkImpairment{0.0, 0.0, 1.5, false});
    FAIL() << "loss 1.5 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("a -> b: loss"), std::string::npos) << e.what();
  }
  SimNetwork net(1, 1.0);
  auto a = net.connect("a", {});
  EXPECT_THROW((void)net.connect("a", {}), std::invalid_argument);
  EXPECT_THROW((void)net.connect("coordinator", {}), std::invalid_argument);
}

}  // namespace
}  // namespace robosync::transport
