#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "loader_refusal.hpp"
#include "robosync/swarm/dds_config.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::swarm {
namespace {

// A small valid swarm; each bad case below edits one line of it.
const std::string kValid = R"(name: test-swarm
control_period: 0.001
duration: 1.0
defaults:
  plant:
    type: planar
    plane: vertical
    links:
      - {length: 0.5, mass: 2.0}
      - {length: 0.4, mass: 1.5, com: 0.2, inertia: 0.02}
  controller: {type: pdplus, kp: [100, 100], kd: 20}
robots:
  - id: arm1
    initial: {q: [0.1, 0.2]}
  - id: arm2
    initial: {q: [0.0, 0.0]}
coupling:
  topology: all-to-all
  gain: 1.0
trajectory:
  type: sinusoid
  amplitude: [0.5, 0.3]
  frequency: 0.25
network:
  default: {delay: 0.001}
)";

std::string edit(const std::string& from, const std::string& to) { return test_support::edited(kValid, from, to); }

/// The error a text is refused with; a test failure when it is accepted.
SwarmFileError refusal(const std::string& text, const std::string& file) {
  try {
    (void)load_swarm_text(text, file);
  } catch (const SwarmFileError& e) {
    return e;
  }
  ADD_FAILURE() << file << " was accepted";
  return SwarmFileError(file, 0, 0, "", "accepted");
}

TEST(SwarmLoader, AValidFileGivesWhatItSays) {
  const SwarmSpec s = load_swarm_text(kValid, "valid.yaml");

  EXPECT_EQ(s.name, "test-swarm");
  ASSERT_EQ(s.robots.size(), 2U);
  EXPECT_EQ(s.robots[1].id, "arm2");
  EXPECT_EQ(s.dof(), 2);
  EXPECT_DOUBLE_EQ(s.robots[0].plant.links[0].com, 0.25);  // uniform rod by default
  EXPECT_DOUBLE_EQ(s.robots[0].plant.links[0].inertia, 2.0 * 0.25 / 12.0);
  EXPECT_EQ(s.robots[0].controller.kd, Eigen::VectorXd::Constant(2, 20.0));  // scalar broadcast
  EXPECT_EQ(s.robots[0].qd0, Eigen::VectorXd::Zero(2));
  EXPECT_EQ(s.coupling.gain, Eigen::VectorXd::Constant(2, 1.0));
  EXPECT_DOUBLE_EQ(s.network.default_link.delay_s, 0.001);
  EXPECT_EQ(make_coupling_graph(s).edges().size(), 2U);
}

TEST(SwarmLoader, ApplyToDdsGivesEachAgentItsInboundLinksAndDropouts) {
  const std::string text = edit("  default: {delay: 0.001}\n",
                                "  apply_to_dds: true\n  default: {delay: 0.001}\n  links:\n"
                                "    - {from: arm2, to: arm1, delay: 0.02, loss: 0.5}\n"
                                "    - {from: coordinator, to: arm1, jitter: 0.003}\n"
                                "  dropouts:\n    - {robot: arm1, from: 0.2, to: 0.4}\n");
  const SwarmSpec s = load_swarm_text(text, "impaired.yaml");
  ASSERT_TRUE(s.network.apply_to_dds);
  EXPECT_FALSE(load_swarm_text(kValid, "valid.yaml").network.apply_to_dds);

  const auto arm1 = inbound_impairment(s, 0, {"arm2"});
  ASSERT_EQ(arm1.peers.size(), 1U);
  EXPECT_DOUBLE_EQ(arm1.peers[0].delay_s, 0.02);
  EXPECT_DOUBLE_EQ(arm1.peers[0].loss, 0.5);
  EXPECT_DOUBLE_EQ(arm1.desired.delay_s, 0.001);  // an override starts from the default
  EXPECT_DOUBLE_EQ(arm1.desired.jitter_s, 0.003);
  ASSERT_EQ(arm1.offline.size(), 1U);
  EXPECT_EQ(arm1.offline[0].from, 200'000'000);
  EXPECT_GE(arm1.capacity, 21U);  // 20 ms of 1 kHz samples in flight
  EXPECT_EQ(arm1.seed, s.seed);

  const auto arm2 = inbound_impairment(s, 1, {"arm1"});
  EXPECT_DOUBLE_EQ(arm2.peers[0].delay_s, 0.001);
  EXPECT_TRUE(arm2.offline.empty());
}

using test_support::BadCase;

class SwarmLoaderRefuses : public ::testing::TestWithParam<BadCase> {};

TEST_P(SwarmLoaderRefuses, ABadFileWithFileLineKeyAndReason) {
  test_support::expect_refused_as(edit(GetParam().from, GetParam().to), GetParam());
}

INSTANTIATE_TEST_SUITE_P(
    Files, SwarmLoaderRefuses,
    ::testing::Values(
        BadCase{"NotYaml", "  gain: 1.0", "  gain: [1.0", 20, "", "not valid YAML"},
        BadCase{"MisspeltKey", "  gain: 1.0", "  gian: 1.0", 19, "coupling.gian", "unknown key"},
        // Found by fuzz_swarm_loader (tests/fuzz/regressions/swarm_loader/key-is-a-list.yaml).
        BadCase{"AListAsAKey", "{length: 0.5, mass: 2.0}", "{length: 0.5, [0.1, 0.2]}", 9, "defaults.plant.links[0]",
                "a key must be a plain name"},
        BadCase{"MissingKey", "duration: 1.0\n", "", 1, "duration", "missing required key"},
        BadCase{"NotANumber", "duration: 1.0", "duration: soon", 3, "duration", "expected a number, got 'soon'"},
        BadCase{"NegativeDuration", "duration: 1.0", "duration: -1", 3, "duration", "out of range"},
        BadCase{"WrongLength", "kp: [100, 100]", "kp: [100, 100, 100]", 11, "defaults.controller.kp",
                "expected 2 numbers (one per joint), got 3"},
        BadCase{"NegativeKp", "kp: [100, 100]", "kp: [100, -5]", 11, "defaults.controller.kp",
                "K_p must be positive definite: joint 2"},
        BadCase{"ZeroKd", "kd: 20", "kd: 0", 11, "defaults.controller.kd", "K_d must be positive definite: joint 1"},
        BadCase{"UnknownController", "type: pdplus", "type: pid", 11, "defaults.controller.type",
                "'pid' is not one of: pdplus"},
        BadCase{"ComPastTheLink", "com: 0.2", "com: 0.5", 10, "defaults.plant.links[1].com", "out of range"},
        BadCase{"ZeroMass", "{length: 0.5, mass: 2.0}", "{length: 0.5, mass: 0}", 9, "defaults.plant.links[0].mass",
                "out of range"},
        BadCase{"DuplicateId", "  - id: arm2", "  - id: arm1", 15, "robots[1].id", "duplicate robot id 'arm1'"},
        BadCase{"BadId", "  - id: arm2", "  - id: 2arm", 15, "robots[1].id", "not a valid robot id"},
        BadCase{"InitialWrongLength", "{q: [0.0, 0.0]}", "{q: [0.0, 0.0, 0.0]}", 16, "robots[1].initial.q",
                "expected 2 numbers"},
        BadCase{"NegativeCouplingGain", "  gain: 1.0", "  gain: -1.0", 19, "coupling.gain",
                "coupling gains K_ij must be positive semi-definite"},
        BadCase{"UnknownTopology", "topology: all-to-all", "topology: mesh", 18, "coupling.topology",
                "'mesh' is not one of"},
        BadCase{"StarWithoutCenter", "topology: all-to-all", "topology: star", 18, "coupling.center",
                "missing required key"},
        BadCase{"LossAboveOne", "{delay: 0.001}", "{delay: 0.001, loss: 1.5}", 25, "network.default.loss",
                "out of range"},
        BadCase{"ApplyToDdsNotABoolean", "  default: {delay: 0.001}", "  default: {delay: 0.001}\n  apply_to_dds: often", 26,
                "network.apply_to_dds", "expected true or false, got 'often'"},
        BadCase{"SlidingModeGainOfTheWrongSign", "{type: pdplus, kp: [100, 100], kd: 20}",
                "{type: sliding_mode, m1_away: [3.5, -1.5]}", 11, "defaults.controller.m1_away",
                "m1_away (M1u)[0] (link 1) = 3.5 must be finite and <= 0"},
        BadCase{"SlidingModeNegativeDeadBand", "{type: pdplus, kp: [100, 100], kd: 20}",
                "{type: sliding_mode, dead_band_width: -0.01}", 11, "defaults.controller.dead_band_width",
                "must be finite and >= 0"},
        BadCase{"SlidingModeMisspeltKey", "{type: pdplus, kp: [100, 100], kd: 20}", "{type: sliding_mode, dbw: 0.01}",
                11, "defaults.controller.dbw", "unknown key"},
        BadCase{"SlidingModeWithPdPlusGains", "{type: pdplus, kp: [100, 100], kd: 20}", "{type: sliding_mode, kd: 20}",
                11, "defaults.controller.kd", "unknown key"},
        BadCase{"SlidingModeFeedForwardOfTheWrongSignForItsSwitch", "{type: pdplus, kp: [100, 100], kd: 20}",
                "{type: sliding_mode, beta: 1.0, feed_forward_switch: reference}", 11,
                "defaults.controller.feed_forward_switch", "feed_forward_switch reference"},
        BadCase{"SlidingModeUnknownFeedForwardSwitch", "{type: pdplus, kp: [100, 100], kd: 20}",
                "{type: sliding_mode, feed_forward_switch: sometimes}", 11, "defaults.controller.feed_forward_switch",
                "'sometimes' is not one of"},
        BadCase{"NegativeFrequency", "frequency: 0.25", "frequency: -0.25", 23, "trajectory.frequency",
                "must be >= 0"}),
    [](const auto& param_info) { return param_info.param.name; });

TEST(SwarmLoader, MixedJointCountsAreRefused) {
  const std::string text = edit("  - id: arm2\n", "  - id: arm2\n    plant: {type: seed_c_redundant}\n");
  try {
    (void)load_swarm_text(text, "mixed.yaml");
    FAIL() << "accepted";
  } catch (const SwarmFileError& e) {
    EXPECT_EQ(e.key(), "robots[1].plant");
    EXPECT_NE(e.reason().find("has 3 joints but robots[0] has 2"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("coupling.space: task"), std::string::npos) << "says how to mix arms: " << e.what();
  }
}

TEST(SwarmLoader, AnExplicitGraphNamesOnlyKnownRobots) {
  const std::string text =
      edit("  topology: all-to-all\n  gain: 1.0\n",
           "  topology: explicit\n  edges:\n    - {robot: arm1, peer: arm2, gain: 1.0}\n    - {robot: arm2, peer: arm9, gain: 1.0}\n");
  const SwarmFileError e = refusal(text, "explicit.yaml");
  EXPECT_EQ(e.line(), 21);
  EXPECT_EQ(e.key(), "coupling.edges[1].peer");
  EXPECT_NE(e.reason().find("no robot with id 'arm9'"), std::string::npos) << e.what();
}

TEST(SwarmLoader, ASlidingModeControllerTakesTheSeedsDefaultsAndWhatItIsGiven) {
  const std::string text = edit("{type: pdplus, kp: [100, 100], kd: 20}",
                                "{type: sliding_mode, dead_band_width: 0.05, alpha: [-9.0, -7.0], latch_handover: false}");

  const SwarmSpec s = load_swarm_text(text, "smc.yaml");

  const auto& c = s.robots[0].controller;
  EXPECT_EQ(c.type, "sliding_mode");
  EXPECT_EQ(c.sliding.dead_band_width, control::Vector2(0.05, 0.05));
  EXPECT_EQ(c.sliding.alpha, control::Vector2(-9.0, -7.0));
  EXPECT_FALSE(c.sliding.latch_handover);
  EXPECT_EQ(c.sliding.m1_away, control::SlidingModeOptions{}.m1_away);
  EXPECT_NE(make_controller(s.robots[0])->describe().find("sliding mode"), std::string::npos);
}

TEST(SwarmLoader, ASlidingModeControllerTakesTheFeedForwardSwitch) {
  const std::string text = edit("{type: pdplus, kp: [100, 100], kd: 20}",
                                "{type: sliding_mode, beta: [-1.766, -0.554], feed_forward_switch: reference}");

  const SwarmSpec s = load_swarm_text(text, "smc.yaml");

  EXPECT_EQ(s.robots[0].controller.sliding.feed_forward_switch, control::FeedForwardSwitch::Reference);
  EXPECT_EQ(s.robots[0].controller.sliding.beta, control::Vector2(-1.766, -0.554));
}

TEST(SwarmLoader, ASlidingModeControllerNeedsTwoJoints) {
  const std::string text = R"(name: three-joints
control_period: 0.001
duration: 1.0
robots:
  - id: arm1
    plant: {type: seed_c_redundant}
    controller: {type: sliding_mode}
    initial: {q: 0.0}
coupling: {topology: none}
trajectory: {type: hold, start: 0.0}
)";
  const SwarmFileError e = refusal(text, "smc3.yaml");
  EXPECT_EQ(e.line(), 7);
  EXPECT_EQ(e.key(), "robots[0].controller.type");
  EXPECT_NE(e.reason().find("2-DOF"), std::string::npos) << e.what();
}

TEST(SwarmLoader, AMissingFileIsNamed) {
  try {
    (void)load_swarm_file("/nonexistent/swarm.yaml");
    FAIL() << "accepted";
  } catch (const SwarmFileError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/swarm.yaml");
    EXPECT_NE(e.reason().find("cannot open"), std::string::npos);
  }
}

TEST(SwarmLoader, AnEmptyFileIsRefused) { EXPECT_THROW((void)load_swarm_text("", "empty.yaml"), SwarmFileError); }

TEST(SwarmLoader, TheMiddlewareIsChosenPerSwarmAndPerRobot) {
  const auto def = load_swarm_text(kValid, "ok.yaml");
  EXPECT_EQ(def.dds.middleware, "fastdds");
  EXPECT_EQ(def.robots[1].middleware, "");
  const auto s = load_swarm_text(edit("  - id: arm2\n", "  - id: arm2\n    middleware: cyclonedds\n") +
                                     "dds: {middleware: fastdds}\n",
                                 "mixed.yaml");
  EXPECT_EQ(s.dds.middleware, "fastdds");
  EXPECT_EQ(s.robots[0].middleware, "");
  EXPECT_EQ(s.robots[1].middleware, "cyclonedds");
  const auto bad = refusal(edit("  - id: arm2\n", "  - id: arm2\n    middleware: opendds\n"), "bad.yaml");
  EXPECT_EQ(bad.key(), "robots[1].middleware");
  EXPECT_EQ(refusal(kValid + "dds: {middleware: zenoh}\n", "bad.yaml").key(), "dds.middleware");
}

TEST(SwarmLoader, TheStateLayoutIsPerRobotUnlessSaidShared) {
  const auto def = load_swarm_text(kValid, "ok.yaml");
  EXPECT_EQ(def.dds.state_layout, "per_robot");
  const auto c = dds_config(def, "arm1");
  EXPECT_TRUE(c.robot_partitions) << "each agent subscribes to its coupled peers' partitions only";
  EXPECT_EQ(c.robots.size(), def.robots.size());
  EXPECT_EQ(transport::robot_partitions(c.partition, {"arm2", "arm3"}),
            (std::vector<std::string>{c.partition + ".arm2", c.partition + ".arm3"}));
  const auto shared = load_swarm_text(kValid + "dds: {state_layout: shared}\n", "shared.yaml");
  EXPECT_EQ(shared.dds.state_layout, "shared");
  EXPECT_FALSE(dds_config(shared, "arm1").robot_partitions);
  const auto bad = refusal(kValid + "dds: {state_layout: per_topic}\n", "bad.yaml");
  EXPECT_EQ(bad.key(), "dds.state_layout");
  EXPECT_NE(bad.reason().find("per_robot"), std::string::npos) << bad.reason();
  // DDS Security's per-robot publish rights need the robot's own partition.
  const auto secured = refusal(kValid + "dds: {state_layout: shared, security: {dir: creds}}\n", "secured.yaml");
  EXPECT_EQ(secured.key(), "dds.state_layout");
  EXPECT_NE(secured.reason().find("always per_robot"), std::string::npos) << secured.reason();
}

TEST(SwarmLoader, TheDesiredStreamRunsEveryStepUnlessADesiredPeriodIsGiven) {
  const auto def = load_swarm_text(kValid, "ok.yaml");
  EXPECT_EQ(def.desired_every(), 1);
  EXPECT_DOUBLE_EQ(def.agent.desired_timeout_s, 0.01);
  // 10 ms at 1 kHz: every 10th step; the agents' timeout then outlasts a period by default.
  const auto slow = load_swarm_text(kValid + "runtime: {desired_period: 0.01}\n", "slow.yaml");
  EXPECT_EQ(slow.desired_every(), 10);
  EXPECT_DOUBLE_EQ(slow.agent.desired_timeout_s, 0.02);
  // A timeout given is kept when it outlasts the period...
  const auto kept = load_swarm_text(kValid + "agent: {desired_timeout: 0.05}\nruntime: {desired_period: 0.01}\n", "kept.yaml");
  EXPECT_DOUBLE_EQ(kept.agent.desired_timeout_s, 0.05);
  // ... and refused, at its own line, when every sample would expire before the next.
  const auto short_timeout = refusal(kValid + "agent: {desired_timeout: 0.005}\nruntime: {desired_period: 0.01}\n", "bad.yaml");
  EXPECT_EQ(short_timeout.key(), "agent.desired_timeout");
  EXPECT_EQ(short_timeout.line(), 26);  // the agent line, after kValid's 25
  EXPECT_NE(short_timeout.reason().find("runtime.desired_period"), std::string::npos) << short_timeout.reason();
  const auto odd = refusal(kValid + "runtime: {desired_period: 0.0025}\n", "bad.yaml");
  EXPECT_EQ(odd.key(), "runtime.desired_period");
  EXPECT_EQ(odd.line(), 26);
  EXPECT_NE(odd.reason().find("multiple of control_period"), std::string::npos) << odd.reason();
  EXPECT_EQ(refusal(kValid + "runtime: {desired_period: -1}\n", "bad.yaml").key(), "runtime.desired_period");
}

TEST(SwarmLoader, AgentsPublishTheirStateEveryStepUnlessAStatePeriodIsGiven) {
  const auto def = load_swarm_text(kValid, "ok.yaml");
  EXPECT_EQ(def.state_every(), 1);
  EXPECT_EQ(def.agent.state_every, 1);
  EXPECT_DOUBLE_EQ(def.agent.peer_timeout_s, 0.05);
  // 2 ms at 1 kHz: every other step; the default peer timeout (50 ms) already outlasts it.
  const auto half = load_swarm_text(kValid + "runtime: {state_period: 0.002}\n", "half.yaml");
  EXPECT_EQ(half.state_every(), 2);
  EXPECT_EQ(half.agent.state_every, 2);
  EXPECT_DOUBLE_EQ(half.agent.peer_timeout_s, 0.05);
  // A period past the default timeout lengthens it when it is left out...
  const auto slow = load_swarm_text(kValid + "runtime: {state_period: 0.06}\n", "slow.yaml");
  EXPECT_EQ(slow.agent.state_every, 60);
  EXPECT_DOUBLE_EQ(slow.agent.peer_timeout_s, 0.07);
  // ... but a peer silent for a lease is reported Down: the period must fit in both leases.
  const auto past_lease = refusal(kValid + "runtime: {state_period: 0.095}\n", "bad.yaml");
  EXPECT_EQ(past_lease.key(), "runtime.state_period");
  EXPECT_NE(past_lease.reason().find("network.lease 0.1 s"), std::string::npos) << past_lease.reason();
  EXPECT_EQ(load_swarm_text(edit("network:\n", "network:\n  lease: 0.5\n") + "runtime: {state_period: 0.2}\n", "leases.yaml")
                .agent.state_every,
            200);
  // ... and refuses it, at its own line, when it is given and every peer would go stale between samples.
  const auto short_timeout = refusal(kValid + "agent: {peer_timeout: 0.004}\nruntime: {state_period: 0.005}\n", "bad.yaml");
  EXPECT_EQ(short_timeout.key(), "agent.peer_timeout");
  EXPECT_EQ(short_timeout.line(), 26);
  EXPECT_NE(short_timeout.reason().find("runtime.state_period"), std::string::npos) << short_timeout.reason();
  const auto odd = refusal(kValid + "runtime: {state_period: 0.0015}\n", "bad.yaml");
  EXPECT_EQ(odd.key(), "runtime.state_period");
  EXPECT_NE(odd.reason().find("multiple of control_period"), std::string::npos) << odd.reason();
  // The state topic's deadline: five state periods unless given (five control periods without a
  // state period), and one the period reaches is refused at its line.
  EXPECT_DOUBLE_EQ(dds_config(def, "arm1").state_deadline_s, 0.005);
  EXPECT_DOUBLE_EQ(dds_config(half, "arm1").state_deadline_s, 0.010);
  EXPECT_DOUBLE_EQ(dds_config(load_swarm_text(kValid + "dds: {deadline: 0.05}\nruntime: {state_period: 0.004}\n", "dl.yaml"), "arm1")
                       .state_deadline_s,
                   0.05);
  const auto short_deadline = refusal(kValid + "dds: {deadline: 0.004}\nruntime: {state_period: 0.004}\n", "bad.yaml");
  EXPECT_EQ(short_deadline.key(), "dds.deadline");
  EXPECT_EQ(short_deadline.line(), 26);
  EXPECT_NE(short_deadline.reason().find("runtime.state_period"), std::string::npos) << short_deadline.reason();
}

TEST(SwarmLoader, TransportIsTheSameChoiceAsMiddleware) {
  const auto s = load_swarm_text(edit("  - id: arm2\n", "  - id: arm2\n    transport: fastdds\n") + "transport: cyclonedds\n",
                                 "transport.yaml");
  EXPECT_EQ(s.dds.middleware, "cyclonedds");
  EXPECT_EQ(s.robots[1].middleware, "fastdds");
  EXPECT_EQ(refusal(edit("  - id: arm2\n", "  - id: arm2\n    transport: fastdds\n    middleware: fastdds\n"), "bad.yaml").key(),
            "robots[1].transport");
  EXPECT_EQ(refusal(kValid + "transport: fastdds\ndds: {middleware: fastdds}\n", "bad.yaml").key(), "transport");
  EXPECT_EQ(refusal(kValid + "transport: udp\n", "bad.yaml").key(), "transport");
}

TEST(SwarmLoader, DiscoveryDefaultsToMulticastAndReadsServersAndPeers) {
  EXPECT_EQ(load_swarm_text(kValid, "ok.yaml").dds.discovery.mode, transport::DiscoveryMode::Multicast);

  const auto one = load_swarm_text(kValid + "dds: {discovery: {mode: server}}\n", "server.yaml");
  ASSERT_EQ(one.dds.discovery.servers.size(), 1U);
  EXPECT_EQ(one.dds.discovery.servers[0].address, "127.0.0.1");
  EXPECT_EQ(one.dds.discovery.servers[0].port, 11811);
  EXPECT_EQ(one.dds.discovery.servers[0].id, 0);
  EXPECT_TRUE(one.dds.start_discovery_server);

  const auto two = load_swarm_text(kValid +
                                       "dds:\n  discovery:\n    mode: server\n    start_server: false\n    servers:\n"
                                       "      - {address: 10.0.0.5, port: 12000}\n      - {address: ds2, id: 7}\n",
                                   "servers.yaml");
  ASSERT_EQ(two.dds.discovery.servers.size(), 2U);
  EXPECT_EQ(two.dds.discovery.servers[0].address, "10.0.0.5");
  EXPECT_EQ(two.dds.discovery.servers[0].port, 12000);
  EXPECT_EQ(two.dds.discovery.servers[1].id, 7);
  EXPECT_EQ(two.dds.discovery.servers[1].port, 11811);
  EXPECT_FALSE(two.dds.start_discovery_server);

  const auto peers = load_swarm_text(kValid + "dds: {discovery: {mode: peers, peers: [127.0.0.1, arm2-host], max_participant_index: 20}}\n",
                                     "peers.yaml");
  EXPECT_EQ(peers.dds.discovery.mode, transport::DiscoveryMode::Peers);
  EXPECT_EQ(peers.dds.discovery.peers, (std::vector<std::string>{"127.0.0.1", "arm2-host"}));
  EXPECT_EQ(peers.dds.discovery.max_participant_index, 20);
}

TEST(SwarmLoader, BadDiscoveryIsRefusedWithTheKey) {
  const auto key_of = [](const std::string& dds, const std::string& reason) {
    try {
      (void)load_swarm_text(kValid + dds, "bad.yaml");
      ADD_FAILURE() << "accepted: " << dds;
      return std::string();
    } catch (const SwarmFileError& e) {
      EXPECT_EQ(e.line(), 26) << e.what();  // the dds line, after kValid's 25
      EXPECT_NE(e.reason().find(reason), std::string::npos) << e.what();
      return e.key();
    }
  };
  EXPECT_EQ(key_of("dds: {discovery: {mode: zeroconf}}\n", "is not one of"), "dds.discovery.mode");
  EXPECT_EQ(key_of("dds: {discovery: {peers: [a]}}\n", "missing"), "dds.discovery.mode");
  EXPECT_EQ(key_of("dds: {discovery: {mode: peers}}\n", "missing"), "dds.discovery.peers");
  EXPECT_EQ(key_of("dds: {discovery: {mode: peers, peers: []}}\n", "non-empty"), "dds.discovery.peers");
  EXPECT_EQ(key_of("dds: {discovery: {mode: peers, peers: ['a\"b']}}\n", "not a host name"), "dds.discovery.peers[0]");
  EXPECT_EQ(key_of("dds: {discovery: {mode: multicast, peers: [a]}}\n", "only used with mode peers"), "dds.discovery.peers");
  EXPECT_EQ(key_of("dds: {discovery: {mode: peers, peers: [a], servers: [{}]}}\n", "only used with mode server"),
            "dds.discovery.servers");
  EXPECT_EQ(key_of("dds: {discovery: {mode: server, servers: [{port: 70000}]}}\n", "out of range"),
            "dds.discovery.servers[0].port");
  EXPECT_EQ(key_of("dds: {discovery: {mode: server, servers: [{id: 1}, {id: 1}]}}\n", "used twice"),
            "dds.discovery.servers[1].id");
  EXPECT_EQ(key_of("dds: {middleware: cyclonedds, discovery: {mode: server}}\n", "Cyclone"), "dds.discovery.mode");
  EXPECT_EQ(key_of("dds: {discovery: {mode: peers, peers: [a], max_participant_index: 500}}\n", "out of range"),
            "dds.discovery.max_participant_index");
}

/// Every example swarm that ships in config/ loads.
TEST(SwarmLoader, EveryShippedConfigLoads) {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(ROBOSYNC_SOURCE_DIR) / "config")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW((void)load_swarm_file(entry.path()));
    ++n;
  }
  EXPECT_GE(n, 2);
}

}  // namespace
}  // namespace robosync::swarm
