// The impairment layer (ImpairedTransport) and the link model it shares with the simulated
// network: a real backend wrapped by it delays, jitters and drops what its reader receives
// exactly as a simulated link draws, released by the caller's clock.

#include <gtest/gtest.h>

#include <set>

#include "robosync/transport/impaired_transport.hpp"
#include "robosync/transport/link_model.hpp"
#include "robosync/transport/sim_transport.hpp"

namespace robosync::transport {
namespace {

constexpr TimeNs kMs = 1'000'000;

/// A backend stand-in: holds the newest sample of each peer and of q_d, as a DDS endpoint does,
/// and records what was published.
class LatestOnlyTransport final : public Transport {
 public:
  explicit LatestOnlyTransport(std::vector<std::string> peers)
      : peers_(std::move(peers)), slots_(peers_.size()), has_(peers_.size(), false) {}
  [[nodiscard]] const std::string& robot_id() const noexcept override { return id_; }
  [[nodiscard]] std::span<const std::string> peer_ids() const noexcept override { return peers_; }
  void publish_state(const StateMessage& /*state*/) noexcept override { ++published; }
  bool latest_peer_state(std::size_t slot, StateMessage& out) noexcept override {
    if (!has_[slot]) return false;
    out = slots_[slot];
    return true;
  }
  bool poll_peer_event(PeerEvent& /*out*/) noexcept override { return false; }
  bool latest_desired(DesiredMessage& out) noexcept override {
    if (!has_desired_) return false;
    out = desired_;
    return true;
  }

  void arrive(std::size_t slot, std::uint64_t sequence, TimeNs source_time) {
    auto& m = slots_[slot];
    m.robot_id = peers_[slot];
    m.incarnation = 7;
    m.sequence = sequence;
    m.source_time = source_time;
    m.q = m.qd = m.qdd = Eigen::VectorXd::Constant(2, static_cast<double>(sequence));
    has_[slot] = true;
  }
  void arrive_desired(std::uint64_t sequence, TimeNs t) {
    desired_.sequence = sequence;
    desired_.source_time = t;
    desired_.q = desired_.qd = desired_.qdd = Eigen::VectorXd::Zero(2);
    has_desired_ = true;
  }
  int published = 0;

 private:
  std::string id_ = "me";
  std::vector<std::string> peers_;
  std::vector<StateMessage> slots_;
  std::vector<bool> has_;
  DesiredMessage desired_;
  bool has_desired_ = false;
};

InboundImpairment one_peer(LinkImpairment link, std::uint64_t seed = 1) {
  InboundImpairment c;
  c.seed = seed;
  c.peers = {link};
  c.capacity = 256;
  return c;
}

/// A peer publishing every ms for `steps` ms, the reader polling every ms: the sequence number
/// it sees at each step (0: nothing yet).
std::vector<std::uint64_t> seen_each_step(const LinkImpairment& link, std::uint64_t seed, int steps) {
  LatestOnlyTransport inner({"peer"});
  ManualClock clock;
  ImpairedTransport sut(inner, clock, one_peer(link, seed));
  std::vector<std::uint64_t> seen;
  StateMessage out;
  for (int k = 0; k < steps; ++k) {
    clock.set(k * kMs);
    inner.arrive(0, static_cast<std::uint64_t>(k + 1), k * kMs);
    seen.push_back(sut.latest_peer_state(0, out) ? out.sequence : 0);
  }
  return seen;
}

TEST(LinkModel, DrawsTheSameFatesAsTheSimulatedNetworksLink) {
  const LinkImpairment link{0.003, 0.002, 0.3, true};
  SimNetwork net(42, 1.0, link);
  auto a = net.connect("a", {});
  auto b = net.connect("b", {"a"});
  LinkModel sut(42, "a", "b", link);

  StateMessage m;
  m.robot_id = "a";
  m.q = m.qd = m.qdd = Eigen::VectorXd::Zero(2);
  std::set<std::uint64_t> model_delivered;
  for (std::uint64_t k = 1; k <= 400; ++k) {
    TimeNs arrival = 0;
    if (sut.schedule(static_cast<TimeNs>(k) * 10 * kMs, arrival)) model_delivered.insert(k);
  }
  // The simulated network, one sample per 10 ms (longer than delay + jitter: each is seen).
  std::set<std::uint64_t> sim_delivered;
  StateMessage got;
  std::uint64_t last = 0;
  for (std::uint64_t k = 1; k <= 401; ++k) {
    net.deliver_until(static_cast<TimeNs>(k) * 10 * kMs);
    if (b->latest_peer_state(0, got) && got.sequence != last) sim_delivered.insert(last = got.sequence);
    if (k <= 400) {
      m.sequence = k;
      a->publish_state(m);
    }
  }

  EXPECT_EQ(sim_delivered, model_delivered);
  EXPECT_EQ(net.stats("a", "b").lost, sut.stats().lost);
  EXPECT_GT(sut.stats().lost, 80U);  // 30 % of 400, give or take
  EXPECT_LT(sut.stats().lost, 160U);
}

// An ideal link makes no draws (schedule() counts them); impaired later, it catches up, so every
// fate from then on is the one of a link that drew all along.
TEST(LinkModel, AnIdealLinkImpairedLaterDrawsWhatItWouldHaveDrawnAllAlong) {
  const LinkImpairment impaired{0.003, 0.002, 0.3, true};
  const LinkImpairment ideal{0.003, 0.0, 0.0, true};
  LinkModel all_along(7, "a", "b", impaired);
  LinkModel later(7, "a", "b", ideal);
  int compared = 0;
  int lost = 0;
  for (std::uint64_t k = 1; k <= 400; ++k) {
    if (k == 151) later.set_impairment(impaired);
    const TimeNs now = static_cast<TimeNs>(k) * kMs;
    TimeNs a1 = 0;
    TimeNs a2 = 0;
    const bool d1 = all_along.schedule(now, a1);
    const bool d2 = later.schedule(now, a2);
    if (k <= 150) {
      EXPECT_TRUE(d2);
      EXPECT_EQ(a2, now + 3 * kMs) << k;  // the ideal link's delay, exactly
      continue;
    }
    EXPECT_EQ(d1, d2) << "sample " << k;
    if (d1 && d2) {
      EXPECT_EQ(a1, a2) << "sample " << k;
    }
    lost += d1 ? 0 : 1;
    ++compared;
  }
  EXPECT_EQ(compared, 250);
  EXPECT_GT(lost, 40);  // 30 % of 250, give or take: the comparison saw losses
}

TEST(LinkModel, SeedsEachLinkFromTheNetworkSeedAndItsEnds) {
  EXPECT_EQ(link_seed(1, "a", "b"), link_seed(1, "a", "b"));
  EXPECT_NE(link_seed(1, "a", "b"), link_seed(1, "b", "a"));
  EXPECT_NE(link_seed(1, "a", "b"), link_seed(2, "a", "b"));
}

TEST(ImpairedTransport, HoldsASampleForTheLinksDelayOnTheCallersClock) {
  const auto seen = seen_each_step(LinkImpairment{0.020, 0.0, 0.0, false}, 1, 60);

  // A sample first seen at step k is released at step k + 20: the reader lags by 20 ms.
  for (int k = 0; k < 20; ++k) EXPECT_EQ(seen[static_cast<std::size_t>(k)], 0U) << k;
  for (int k = 20; k < 60; ++k) EXPECT_EQ(seen[static_cast<std::size_t>(k)], static_cast<std::uint64_t>(k - 19)) << k;
}

TEST(ImpairedTransport, WithAnIdealLinkPassesEverySampleAtOnce) {
  const auto seen = seen_each_step(LinkImpairment{}, 1, 30);

  for (int k = 0; k < 30; ++k) EXPECT_EQ(seen[static_cast<std::size_t>(k)], static_cast<std::uint64_t>(k + 1));
}

TEST(ImpairedTransport, DropsAndJittersTheSameWayForTheSameSeed) {
  const LinkImpairment link{0.005, 0.004, 0.25, false};

  const auto first = seen_each_step(link, 9, 500);
  const auto again = seen_each_step(link, 9, 500);
  const auto other = seen_each_step(link, 10, 500);

  EXPECT_EQ(first, again);
  EXPECT_NE(first, other);
}

TEST(ImpairedTransport, LosesWhatTheLinkModelLosesWithTheSameSeed) {
  const LinkImpairment link{0.0, 0.0, 0.4, false};
  LatestOnlyTransport inner({"peer"});
  ManualClock clock;
  ImpairedTransport sut(inner, clock, one_peer(link, 5));
  LinkModel model(5, "peer", "me", link);  // the link the layer models: peer -> me

  StateMessage out;
  for (std::uint64_t k = 1; k <= 300; ++k) {
    clock.set(static_cast<TimeNs>(k) * kMs);
    inner.arrive(0, k, static_cast<TimeNs>(k) * kMs);
    TimeNs arrival = 0;
    const bool delivered = model.schedule(static_cast<TimeNs>(k) * kMs, arrival);
    const bool got_it = sut.latest_peer_state(0, out) && out.sequence == k;
    EXPECT_EQ(got_it, delivered) << "sample " << k;
  }
  EXPECT_EQ(sut.link_stats(0).lost, model.stats().lost);
  EXPECT_EQ(sut.peer_stats(0).lost, model.stats().lost);  // what did not reach the reader is lost
}

TEST(ImpairedTransport, NeverReleasesASampleBeforeItsDelayNorPastDelayPlusJitter) {
  const LinkImpairment link{0.010, 0.006, 0.0, false};
  LatestOnlyTransport inner({"peer"});
  ManualClock clock;
  ImpairedTransport sut(inner, clock, one_peer(link));

  StateMessage out;
  std::uint64_t last = 0;
  for (int k = 0; k < 1000; ++k) {
    const TimeNs now = k * kMs;
    clock.set(now);
    inner.arrive(0, static_cast<std::uint64_t>(k + 1), now);
    if (sut.latest_peer_state(0, out) && out.sequence != last) {
      last = out.sequence;
      const TimeNs age = now - out.source_time;
      EXPECT_GE(age, 10 * kMs);
      EXPECT_LE(age, 17 * kMs);  // 16 ms plus the poll's granularity
    }
  }
  EXPECT_GT(last, 900U);
}

TEST(ImpairedTransport, DelaysTheDesiredStreamOnTheCoordinatorsLink) {
  LatestOnlyTransport inner({"peer"});
  ManualClock clock;
  InboundImpairment c = one_peer({});
  c.desired = LinkImpairment{0.005, 0.0, 0.0, false};
  ImpairedTransport sut(inner, clock, c);

  DesiredMessage out;
  inner.arrive_desired(1, 0);
  EXPECT_FALSE(sut.latest_desired(out));
  clock.set(4 * kMs);
  EXPECT_FALSE(sut.latest_desired(out));
  clock.set(5 * kMs);
  ASSERT_TRUE(sut.latest_desired(out));
  EXPECT_EQ(out.sequence, 1U);
}

TEST(ImpairedTransport, ARobotInADropoutNeitherPublishesNorReceives) {
  LatestOnlyTransport inner({"peer"});
  ManualClock clock;
  InboundImpairment c = one_peer({});
  c.offline = {{100 * kMs, 200 * kMs}};
  ImpairedTransport sut(inner, clock, c);
  sut.set_origin(1000 * kMs);

  StateMessage own, out;
  std::uint64_t received_in_window = 0;
  for (int k = 0; k < 300; ++k) {
    clock.set(1000 * kMs + k * kMs);
    inner.arrive(0, static_cast<std::uint64_t>(k + 1), clock.now());
    sut.publish_state(own);
    if (sut.latest_peer_state(0, out) && k >= 100 && k < 200 && out.sequence > 100) ++received_in_window;
  }

  EXPECT_EQ(inner.published, 200);
  EXPECT_EQ(sut.suppressed_publishes(), 100U);
  EXPECT_EQ(received_in_window, 0U);
  EXPECT_EQ(sut.link_stats(0).dropped_offline, 100U);
  EXPECT_TRUE(sut.latest_peer_state(0, out));
  EXPECT_EQ(out.sequence, 300U);  // back after the window
}

TEST(ImpairedTransport, CountsWhatDoesNotFitTheHeldRing) {
  LatestOnlyTransport inner({"peer"});
  ManualClock clock;
  InboundImpairment c = one_peer(LinkImpairment{0.050, 0.0, 0.0, false});
  c.capacity = 10;  // 50 samples are in flight at 50 ms and 1 kHz
  ImpairedTransport sut(inner, clock, c);

  StateMessage out;
  for (int k = 0; k < 100; ++k) {
    clock.set(k * kMs);
    inner.arrive(0, static_cast<std::uint64_t>(k + 1), k * kMs);
    (void)sut.latest_peer_state(0, out);
  }
  EXPECT_GT(sut.link_stats(0).overflow, 0U);
  EXPECT_EQ(sut.peer_stats(0).lost, sut.link_stats(0).overflow);
}

TEST(ImpairedTransport, SizesItsRingForTheLongestDelay) {
  EXPECT_GE(held_capacity(LinkImpairment{0.050, 0.010, 0.0, false}, 0.001), 61U);
  EXPECT_GE(held_capacity(LinkImpairment{}, 0.001), 16U);
}

TEST(ImpairedTransport, RefusesALinkListThatDoesNotMatchThePeers) {
  LatestOnlyTransport inner({"a", "b"});
  ManualClock clock;
  EXPECT_THROW(ImpairedTransport(inner, clock, one_peer({})), std::invalid_argument);
  InboundImpairment bad;
  bad.peers = {LinkImpairment{-1.0, 0.0, 0.0, false}, LinkImpairment{}};
  EXPECT_THROW(ImpairedTransport(inner, clock, bad), std::invalid_argument);
}

}  // namespace
}  // namespace robosync::transport
