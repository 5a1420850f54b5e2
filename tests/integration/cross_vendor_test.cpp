// Fast DDS and Cyclone DDS in one process, on a private domain and partition: every wire type
// written through one vendor's backend decodes field by field, identically, through the other's,
// in both directions (type names, key, XCDR1 and QoS match on the wire: docs/dds.md).

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <thread>

#include "robosync/transport/cyclonedds.hpp"
#include "robosync/transport/dds.hpp"
#include "robosync/transport/dds_factory.hpp"

namespace robosync::transport {
namespace {

using Clock = std::chrono::steady_clock;

/// Polls `done` every 5 ms, calling `tick` (the writes: best effort may drop any one) first,
/// for at most `timeout_s`. Discovery across vendors sometimes takes ~1 s: wait, never sleep.
bool eventually(const std::function<void()>& tick, const std::function<bool()>& done, double timeout_s = 15.0) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    tick();
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

Vector vec(std::initializer_list<double> v) {
  Vector out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

void expect_same(const Vector& a, const Vector& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    // Bit-exact: the value went through two serializers, not through arithmetic.
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a[i]), std::bit_cast<std::uint64_t>(b[i])) << what << "[" << i << "]";
  }
}

DdsConfig private_config(const std::string& direction) {
  DdsConfig c;
  c.domain_id = 201;
  c.partition = "cross-vendor-" + std::to_string(::getpid()) + "-" + direction;
  c.lease_s = 1.0;
  c.state_deadline_s = 0.05;
  return c;
}

struct Direction {
  Middleware writer;
  Middleware reader;
};

class CrossVendor : public ::testing::TestWithParam<Direction> {};

TEST_P(CrossVendor, EveryWireTypeDecodesFieldByFieldOnTheOtherVendor) {
  const auto [wv, rv] = GetParam();
  const DdsConfig cfg = private_config(std::string(to_string(wv)) + "-to-" + to_string(rv));
  // The writing side: agent "a" (state, status) and a coordinator (desired, command) on wv. The
  // reading side: agent "b" (state, desired, command) and a coordinator (status) on rv.
  auto a = make_dds_agent(wv, cfg, "a", {"b"});
  auto coord_w = make_dds_coordinator(wv, cfg);
  auto b = make_dds_agent(rv, cfg, "b", {"a"});
  auto coord_r = make_dds_coordinator(rv, cfg);

  StateMessage st;
  st.robot_id = "a";
  st.incarnation = 0xfedcba9876543210ULL;
  st.sequence = 41;
  st.source_time = -1234567890123LL;
  st.q = vec({1.0 / 3.0, -0.0, 1e-300, std::numeric_limits<double>::max()});
  st.qd = vec({std::numeric_limits<double>::denorm_min(), -2.5, 3.25, 7.0});
  st.qdd = vec({-1e300, 0.1, 0.2, 0.3});
  st.x = vec({0.123456789012345, -0.987654321});
  st.xd = vec({1e-9, -1e9});
  st.xdd = vec({std::numeric_limits<double>::infinity(), -42.0});

  DesiredMessage d;
  d.sequence = 0xffffffffffffffffULL;
  d.source_time = 987654321987654321LL;
  d.q = vec({0.5, -0.25, 0.125});
  d.qd = vec({1.0 / 7.0, 2.0 / 7.0, 3.0 / 7.0});
  d.qdd = vec({-9.81, 0.0, 9.81});

  RunCommand c;
  c.run_id = 0x0123456789abcdefULL;
  c.kind = CommandKind::Stop;
  c.start_time = 5000000000LL;
  c.duration_s = 12.75;
  c.trajectory_yaml = "type: sinusoid\noffset: [0, 0.2]\namplitude: [0.5, 0.3]\n" + std::string(4000, 'x');

  AgentStatus s;
  s.robot_id = "a";
  s.incarnation = 77;
  s.time = 123456789;
  s.phase = AgentPhase::Failed;
  s.run_id = c.run_id;
  s.run_start_time = -5;
  s.run_duration_s = 1.0 / 3.0;
  s.peers_used = 3;
  s.steps = 1ULL << 40;
  s.overruns = 9;
  s.sync_error = 1e-12;
  s.tracking_error = 2.5e-3;
  s.coordinator_alive = true;

  StateMessage got_state;
  DesiredMessage got_desired;
  RunCommand got_command;
  AgentStatus got_status;
  bool has_status = false;
  const bool all = eventually(
      [&] {
        a->publish_state(st);
        a->publish_status(s);
        coord_w->publish_desired(d);
      },
      [&] {
        has_status = false;
        for (const auto& x : coord_r->statuses()) {
          if (x.robot_id == "a") got_status = x, has_status = true;
        }
        return b->latest_peer_state(0, got_state) && b->latest_desired(got_desired) && has_status;
      });
  coord_w->publish_command(c);  // reliable, transient local: once is enough
  const bool command = eventually([] {}, [&] { return b->latest_command(got_command); });
  ASSERT_TRUE(all) << "state " << b->latest_peer_state(0, got_state) << ", desired " << b->latest_desired(got_desired)
                   << ", status " << has_status;
  ASSERT_TRUE(command);

  EXPECT_EQ(got_state.robot_id, st.robot_id);
  EXPECT_EQ(got_state.incarnation, st.incarnation);
  EXPECT_EQ(got_state.sequence, st.sequence);
  EXPECT_EQ(got_state.source_time, st.source_time);
  expect_same(got_state.q, st.q, "q");
  expect_same(got_state.qd, st.qd, "qd");
  expect_same(got_state.qdd, st.qdd, "qdd");
  expect_same(got_state.x, st.x, "x");
  expect_same(got_state.xd, st.xd, "xd");
  expect_same(got_state.xdd, st.xdd, "xdd");
  const auto stats = b->peer_stats(0);
  EXPECT_GT(stats.received, 0U);
  EXPECT_EQ(stats.lost, 0U) << "the same sequence number every time: no gap";
  EXPECT_EQ(b->dropped_unknown_robot(), 0U);

  EXPECT_EQ(got_desired.sequence, d.sequence);
  EXPECT_EQ(got_desired.source_time, d.source_time);
  expect_same(got_desired.q, d.q, "desired q");
  expect_same(got_desired.qd, d.qd, "desired qd");
  expect_same(got_desired.qdd, d.qdd, "desired qdd");

  EXPECT_EQ(got_command.run_id, c.run_id);
  EXPECT_EQ(got_command.kind, c.kind);
  EXPECT_EQ(got_command.start_time, c.start_time);
  EXPECT_EQ(got_command.duration_s, c.duration_s);
  EXPECT_EQ(got_command.trajectory_yaml, c.trajectory_yaml);
  EXPECT_TRUE(b->coordinator_alive()) << "the other vendor's command writer is matched";

  EXPECT_EQ(got_status.robot_id, s.robot_id);
  EXPECT_EQ(got_status.incarnation, s.incarnation);
  EXPECT_EQ(got_status.time, s.time);
  EXPECT_EQ(got_status.phase, s.phase);
  EXPECT_EQ(got_status.run_id, s.run_id);
  EXPECT_EQ(got_status.run_start_time, s.run_start_time);
  EXPECT_EQ(got_status.run_duration_s, s.run_duration_s);
  EXPECT_EQ(got_status.peers_heard, 0U) << "the backend fills in the peers it heard (a heard none)";
  EXPECT_EQ(got_status.peers_used, s.peers_used);
  EXPECT_EQ(got_status.steps, s.steps);
  EXPECT_EQ(got_status.overruns, s.overruns);
  EXPECT_EQ(got_status.sync_error, s.sync_error);
  EXPECT_EQ(got_status.tracking_error, s.tracking_error);
  EXPECT_EQ(got_status.coordinator_alive, s.coordinator_alive);

  // A sequence gap within the incarnation is counted as loss on the other vendor too.
  StateMessage next = st;
  next.sequence = st.sequence + 5;
  ASSERT_TRUE(eventually([&] { a->publish_state(next); },
                         [&] { return b->latest_peer_state(0, got_state) && got_state.sequence == next.sequence; }));
  EXPECT_EQ(b->peer_stats(0).lost, 4U);
}

TEST_P(CrossVendor, APeerThatStopsWritingGoesDownAfterItsLease) {
  const auto [wv, rv] = GetParam();
  DdsConfig cfg = private_config(std::string("lease-") + to_string(wv) + "-to-" + to_string(rv));
  cfg.lease_s = 0.3;
  auto b = make_dds_agent(rv, cfg, "b", {"a"});
  auto a = make_dds_agent(wv, cfg, "a", {"b"});
  StateMessage st;
  st.robot_id = "a";
  st.q = vec({1.0, 2.0});
  PeerEvent e;
  bool up = false;
  ASSERT_TRUE(eventually(
      [&] {
        ++st.sequence;
        a->publish_state(st);
      },
      [&] {
        while (b->poll_peer_event(e)) up = up || e.kind == PeerEventKind::Up;
        return up;
      }));
  // a stops writing (its participant stays): MANUAL_BY_TOPIC liveliness lapses after the lease.
  const auto stopped = Clock::now();
  bool down = false;
  ASSERT_TRUE(eventually([] {},
                         [&] {
                           while (b->poll_peer_event(e)) down = down || e.kind == PeerEventKind::Down;
                           return down;
                         },
                         10.0));
  const double after = std::chrono::duration<double>(Clock::now() - stopped).count();
  EXPECT_GE(after, 0.5 * cfg.lease_s);
  EXPECT_LT(after, 3.0 * cfg.lease_s + 0.5) << "down after " << after << " s";
  RecordProperty("down_after_s", std::to_string(after));
  EXPECT_GT(b->peer_stats(0).deadline_missed, 0U) << "the state deadline (50 ms) lapsed too";
}

/// The per-robot state layout (dds.state_layout per_robot, the default) on the wire: b, coupled
/// to a only, hears a and never c, whichever vendor writes; a coordinator hears every robot's
/// status; in the shared layout the same b receives c's samples (and drops them as a stranger's).
TEST_P(CrossVendor, PerRobotPartitionsSendAnAgentItsCoupledPeersOnly) {
  const auto [wv, rv] = GetParam();
  for (const bool per_robot : {true, false}) {
    DdsConfig cfg = private_config(std::string(per_robot ? "layout-" : "shared-") + to_string(wv) + "-to-" + to_string(rv));
    cfg.robot_partitions = per_robot;
    cfg.robots = {"a", "b", "c"};
    auto b = make_dds_agent(rv, cfg, "b", {"a"});
    auto coordinator = make_dds_coordinator(rv, cfg);
    auto a = make_dds_agent(wv, cfg, "a", {"b"});
    auto c = make_dds_agent(wv, cfg, "c", {});
    StateMessage sa, sc;
    sa.robot_id = "a";
    sc.robot_id = "c";
    sa.q = sc.q = vec({1.0, 2.0});
    AgentStatus status_a, status_c;
    status_a.robot_id = "a";
    status_c.robot_id = "c";
    StateMessage got;
    auto heard_both = [&] {
      bool ha = false, hc = false;
      for (const auto& st : coordinator->statuses()) {
        ha = ha || st.robot_id == "a";
        hc = hc || st.robot_id == "c";
      }
      return ha && hc;
    };
    // Until b has a's state and the coordinator both statuses, then 200 more writes of each.
    int after = 0;
    ASSERT_TRUE(eventually(
        [&] {
          ++sa.sequence;
          ++sc.sequence;
          a->publish_state(sa);
          c->publish_state(sc);
          a->publish_status(status_a);
          c->publish_status(status_c);
        },
        [&] { return b->latest_peer_state(0, got) && heard_both() && ++after > 200; }))
        << (per_robot ? "per_robot" : "shared");
    EXPECT_EQ(got.robot_id, "a");
    if (per_robot) {
      EXPECT_EQ(b->dropped_unknown_robot(), 0U) << "c's samples reached b, which is not coupled to c";
    } else {
      EXPECT_GT(b->dropped_unknown_robot(), 0U) << "the shared layout hands b every robot's samples";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Vendors, CrossVendor,
                         ::testing::Values(Direction{Middleware::FastDds, Middleware::CycloneDds},
                                           Direction{Middleware::CycloneDds, Middleware::FastDds},
                                           Direction{Middleware::CycloneDds, Middleware::CycloneDds}),
                         [](const auto& p) {
                           return std::string(to_string(p.param.writer)) + "_to_" + to_string(p.param.reader);
                         });

/// More robots than Fast DDS's default max_instances (10) on the keyed state and status topics:
/// every agent must hear every peer and the coordinator every agent (a swarm of 16 once stalled
/// with each reader holding 10 instances).
class SwarmSize : public ::testing::TestWithParam<Middleware> {};

TEST_P(SwarmSize, EveryAgentOfATwelveRobotSwarmHearsAllItsPeers) {
  constexpr int kRobots = 12;
  DdsConfig cfg = private_config(std::string("size-") + to_string(GetParam()));
  std::vector<std::string> ids;
  for (int i = 0; i < kRobots; ++i) ids.push_back("r" + std::to_string(i));
  std::vector<std::unique_ptr<AgentEndpoint>> agents;
  for (const auto& id : ids) {
    std::vector<std::string> peers;
    for (const auto& other : ids) {
      if (other != id) peers.push_back(other);
    }
    agents.push_back(make_dds_agent(GetParam(), cfg, id, peers));
  }
  auto coordinator = make_dds_coordinator(GetParam(), cfg);
  std::uint64_t seq = 0;
  auto tick = [&] {
    ++seq;
    for (std::size_t i = 0; i < agents.size(); ++i) {
      StateMessage st;
      st.robot_id = ids[i];
      st.sequence = seq;
      st.source_time = static_cast<TimeNs>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count());
      st.q = vec({0.1, 0.2});
      st.qd = vec({0.0, 0.0});
      st.qdd = vec({0.0, 0.0});
      agents[i]->publish_state(st);
      AgentStatus status;
      status.robot_id = ids[i];
      status.time = st.source_time;
      agents[i]->publish_status(status);
    }
  };
  auto all_heard = [&] {
    for (const auto& a : agents) {
      for (std::size_t k = 0; k < kRobots - 1; ++k) {
        if (a->peer_stats(k).received == 0) return false;
      }
    }
    return coordinator->statuses().size() == static_cast<std::size_t>(kRobots);
  };
  EXPECT_TRUE(eventually(tick, all_heard, 20.0)) << "coordinator hears " << coordinator->statuses().size() << " of " << kRobots;
}

INSTANTIATE_TEST_SUITE_P(Vendors, SwarmSize, ::testing::Values(Middleware::FastDds, Middleware::CycloneDds),
                         [](const auto& p) { return std::string(to_string(p.param)); });

TEST(CycloneConfig, PeersModeListsThePeersAndTurnsMulticastOff) {
  DdsConfig c;
  c.loopback_only = false;
  c.discovery.mode = DiscoveryMode::Peers;
  c.discovery.peers = {"10.0.0.2", "arm2"};
  c.discovery.max_participant_index = 20;
  const std::string x = cyclonedds_domain_config(c);
  EXPECT_NE(x.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos) << x;
  EXPECT_NE(x.find("<Peer address=\"10.0.0.2\"/><Peer address=\"arm2\"/>"), std::string::npos) << x;
  EXPECT_NE(x.find("<MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>"), std::string::npos) << x;
  EXPECT_EQ(x.find("127.0.0.1"), std::string::npos) << x;
  c.discovery.mode = DiscoveryMode::Server;
  c.discovery.servers = {DiscoveryServer{}};
  EXPECT_THROW((void)cyclonedds_domain_config(c), std::invalid_argument);
}

TEST(CycloneConfig, LoopbackOnlyTurnsMulticastOffAndPeersWithLoopback) {
  DdsConfig c;
  const std::string x = cyclonedds_domain_config(c);
  EXPECT_NE(x.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos) << x;
  EXPECT_NE(x.find("<Peer address=\"127.0.0.1\"/>"), std::string::npos) << x;
  EXPECT_NE(x.find("<NetworkInterface name=\"lo\"/>"), std::string::npos) << x;
  c.loopback_only = false;
  EXPECT_EQ(cyclonedds_domain_config(c).find("127.0.0.1"), std::string::npos);
}

}  // namespace
}  // namespace robosync::transport
