// DDS Security with real processes (docs/security.md): credentials from `robosync security
// init`, a secured swarm under `robosync launch`, and what a participant without the right
// credentials can do (nothing). Domains 170-179; every test kills what it started.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <thread>

#include "process_util.hpp"
#include "robosync/swarm/security.hpp"
#include "robosync/transport/dds.hpp"
#include "robosync/transport/fastdds.hpp"

namespace robosync::testing {
namespace {

const std::vector<std::string> kRobots{"arm1", "arm2", "arm3"};

/// A three-arm test swarm secured with credentials in `dir`/creds (written by the real CLI).
fs::path secured_swarm(const fs::path& dir, const std::string& name, int domain, double duration,
                       const std::string& init_extra = "") {
  const fs::path file = test_swarm(dir, name, domain, duration, 0.2, "security: {dir: creds}");
  const auto init = run_command(std::string(ROBOSYNC_BIN) + " security init " + file.string() + " --out " +
                                (dir / "creds").string() + init_extra);
  EXPECT_EQ(init.exit_code, 0) << init.output;
  return file;
}

/// The credentials of another swarm with the same robots: a CA of its own.
fs::path foreign_credentials(const fs::path& dir, const fs::path& swarm) {
  const auto init = run_command(std::string(ROBOSYNC_BIN) + " security init " + swarm.string() + " --out " +
                                (dir / "foreign").string());
  EXPECT_EQ(init.exit_code, 0) << init.output;
  return dir / "foreign";
}

struct Swarm {
  Swarm(const fs::path& file, const fs::path& out) {
    for (const auto& r : kRobots) {
      agents.push_back(std::make_unique<Process>(
          ROBOSYNC_AGENT_BIN, std::vector<std::string>{"--swarm", file.string(), "--robot", r, "--out", out.string()},
          out / (r + ".log")));
    }
    coordinator = std::make_unique<Process>(ROBOSYNC_COORDINATOR_BIN,
                                            std::vector<std::string>{"--swarm", file.string(), "--out", out.string()},
                                            out / "coordinator.log");
  }
  void expect_clean_end() {
    for (auto& a : agents) EXPECT_EQ(a->wait(60), 0) << a->output();
    EXPECT_EQ(coordinator->wait(30), 0) << coordinator->output();
  }
  std::vector<std::unique_ptr<Process>> agents;
  std::unique_ptr<Process> coordinator;
};

/// The DDS configuration of the swarm's robots as a test-side participant builds it (the same
/// partitions, lease and deadline), with `security` (or none).
transport::DdsConfig like_the_swarm(const std::string& name, int domain, const transport::DdsSecurity& security) {
  transport::DdsConfig c;
  c.domain_id = domain;
  c.partition = unique_name(name);
  c.lease_s = 0.2;
  c.state_deadline_s = 5 * kTestPeriod;
  c.robot_partitions = true;
  c.robots = kRobots;
  c.security = security;
  return c;
}

/// Publishes states as `claimed` from a test-side participant for ~1 s while the swarm runs
/// (NaN positions every other sample: a controller fed one would show it), then returns how many
/// of the swarm's samples that participant received.
std::uint64_t inject(transport::AgentEndpoint& intruder, const std::string& claimed) {
  transport::StateMessage m;
  m.robot_id = claimed;
  m.incarnation = 99;
  for (int k = 1; k <= 100; ++k) {
    m.sequence = static_cast<std::uint64_t>(k);
    m.source_time = swarm_time_ns();
    m.q = Eigen::VectorXd::Constant(2, k % 2 == 0 ? std::nan("") : 3.0);
    m.qd = Eigen::VectorXd::Zero(2);
    m.qdd = Eigen::VectorXd::Zero(2);
    intruder.publish_state(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::uint64_t heard = 0;
  for (std::size_t j = 0; j < intruder.peer_ids().size(); ++j) heard += intruder.peer_stats(j).received;
  return heard;
}

/// Every agent of the run under `out` used its peers, dropped no sample an intruder could have
/// caused but `except`, and the swarm synchronized as an undisturbed one does.
void expect_undisturbed(const fs::path& out, const std::string& except = "") {
  for (const auto& r : kRobots) {
    const auto j = read_json(out / (r + ".json"));
    EXPECT_TRUE(j["secured"].get<bool>()) << r;
    EXPECT_GT(j["samples_received"].get<int>(), 0) << r;
    for (const char* why : {"nonfinite", "dimension", "unknown_robot", "impersonating", "wrong_id"}) {
      if (why != except) {
        EXPECT_EQ(j["dropped"][why].get<int>(), 0) << r << " dropped " << why << ": " << j.dump(2);
      }
    }
    EXPECT_EQ(j["controller_faults"].get<int>(), 0) << r;
  }
  EXPECT_LT(max_q_difference(out / "arm1.csv", out / "arm2.csv", 2, 4.0, 5.1), 1e-3) << "the swarm was upset";
}

TEST(Security, ASecuredSwarmConvergesUnderLaunch) {
  const auto out = fresh_dir("sec-launch");
  const auto file = secured_swarm(out, "sec-launch", 170, 4.0);
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", (out / "run").string(), "--no-plots"}, out / "launch.log");
  ASSERT_EQ(launch.wait(120), 0) << launch.output();
  EXPECT_NE(launch.output().find("DDS Security on"), std::string::npos) << launch.output();
  const auto s = read_json(out / "run/summary.json");
  EXPECT_TRUE(s["secured"].get<bool>());
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-3) << launch.output();
  for (const auto& r : kRobots) {
    const auto j = read_json(out / "run" / (r + ".json"));
    EXPECT_TRUE(j["secured"].get<bool>());
    EXPECT_TRUE(j["completed"].get<bool>()) << j.dump(2);
    EXPECT_GT(j["samples_received"].get<int>(), 1000) << r << ": it heard its two peers at 500 Hz";
  }
}

/// Publishes statuses as `claimed` for ~1 s: a new incarnation, phase done, a huge sync error
/// (the coordinator would report a restart, and the run as upset, had it taken one).
void inject_statuses(transport::AgentEndpoint& intruder, const std::string& claimed) {
  transport::AgentStatus s;
  s.robot_id = claimed;
  s.incarnation = 99;
  s.phase = transport::AgentPhase::Done;
  s.sync_error = 1e3;
  for (int k = 1; k <= 100; ++k) {
    s.time = swarm_time_ns();
    s.steps = static_cast<std::uint64_t>(k);
    intruder.publish_status(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

using Intruder = std::function<std::unique_ptr<transport::AgentEndpoint>(const fs::path& dir, const fs::path& file)>;

/// Waits up to `timeout_s` until `intruder` has matched what the test watches: a q_d sample from
/// the coordinator (whose status readers must drop its forged statuses) and a state from every
/// peer but `claimed` (whose state readers must drop its forged states). Its handshakes with the
/// swarm's participants run beside theirs and may take seconds each (4.6 s seen, docs/security.md),
/// what it sends before a reader matched it is lost to best effort, and Fast DDS 2.9.1 gives up a
/// handshake that failed: so a fixed wait tests the handshakes, not the readers' drop (a clean
/// clone's CI once saw the coordinator drop none of the forged statuses while arm3 dropped the
/// states). Returns what had not matched by then ("" when all had).
std::string unmatched(transport::AgentEndpoint& intruder, const std::string& claimed, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  transport::DesiredMessage d;
  for (;;) {
    std::string missing = intruder.latest_desired(d) ? "" : " the coordinator";
    for (std::size_t j = 0; j < intruder.peer_ids().size(); ++j) {
      if (intruder.peer_ids()[j] != claimed && intruder.peer_stats(j).received == 0) missing += " " + intruder.peer_ids()[j];
    }
    if (missing.empty() || std::chrono::steady_clock::now() > deadline) return missing;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

/// Runs the secured swarm by hand on `domain` and lets `intruder_of` (made once the swarm is up)
/// inject states as `claimed`; returns what the intruder heard. A `genuine` intruder (the swarm's
/// own credentials) injects statuses too, once it has matched the swarm (a second participant,
/// with handshakes afresh, when the first has not in 5 s, as an agent does after 10 s), in a run
/// long enough for both; the others have nothing to wait for and inject 1 s into the run.
std::uint64_t run_with_intruder(const std::string& name, int domain, const Intruder& intruder_of, const std::string& claimed,
                                fs::path& out, bool genuine = false) {
  out = fresh_dir(name);
  const auto file = secured_swarm(out, name, domain, genuine ? 14.0 : 5.0);
  Swarm swarm(file, out);
  // Made while the swarm discovers itself: secured matching takes seconds (docs/security.md), so
  // by the time it writes "nothing arrived" is not "nothing arrived yet"; and its handshakes'
  // CPU does not land in the control loops on a loaded machine.
  auto intruder = intruder_of(out, file);
  EXPECT_TRUE(swarm.coordinator->wait_for_output("starts in", 60)) << swarm.coordinator->output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  if (genuine) {
    constexpr double kFirstWait_s = 5.0, kSecondWait_s = 6.0;
    if (const std::string first = unmatched(*intruder, claimed, kFirstWait_s); !first.empty()) {
      std::cerr << "the intruder had not matched" << first << " in " << kFirstWait_s << " s: a new participant\n";
      intruder.reset();
      intruder = intruder_of(out, file);
      const std::string second = unmatched(*intruder, claimed, kSecondWait_s);
      EXPECT_EQ(second, "") << "a participant with a robot's own credentials had not matched these in " << kFirstWait_s
                            << " s, nor a second one in " << kSecondWait_s << " s";
    }
  }
  std::thread status_injector;
  if (genuine) status_injector = std::thread([&] { inject_statuses(*intruder, claimed); });
  const std::uint64_t heard = inject(*intruder, claimed);
  if (status_injector.joinable()) status_injector.join();
  swarm.expect_clean_end();
  return heard;
}

TEST(Security, AParticipantWithoutCredentialsSeesAndInjectsNothing) {
  fs::path out;
  const auto heard = run_with_intruder(
      "sec-plain", 171,
      [](const fs::path&, const fs::path&) {
        return transport::make_fastdds_agent(like_the_swarm("sec-plain", 171, {}), "arm2", {"arm1", "arm3"});
      },
      "arm2", out);
  EXPECT_EQ(heard, 0U) << "an unauthenticated participant matched the swarm's writers";
  expect_undisturbed(out);
}

TEST(Security, AParticipantWithAForeignCaIdentitySeesAndInjectsNothing) {
  fs::path out;
  const auto heard = run_with_intruder(
      "sec-foreign", 172,
      [](const fs::path& dir, const fs::path& file) {
        const auto creds = swarm::security_files(foreign_credentials(dir, file), "arm2");
        return transport::make_fastdds_agent(like_the_swarm("sec-foreign", 172, creds), "arm2", {"arm1", "arm3"});
      },
      "arm2", out);
  EXPECT_EQ(heard, 0U) << "a participant of another CA matched the swarm's writers";
  expect_undisturbed(out);
}

TEST(Security, ARobotsGenuineCredentialsCannotSpeakForAnotherRobot) {
  // A second participant with arm1's own credentials (a compromised arm1) writes states naming
  // arm2 in arm1's partition, the only one its permissions let it write to: the readers there
  // know whose partition it is and drop them.
  // Its statuses naming arm2, sent from arm1's partition, are dropped by the coordinator's
  // reader there: else arm2 would seem restarted, done and out of sync.
  fs::path out;
  (void)run_with_intruder(
      "sec-spoof", 173,
      [](const fs::path& dir, const fs::path&) {
        return transport::make_fastdds_agent(like_the_swarm("sec-spoof", 173, swarm::security_files(dir / "creds", "arm1")),
                                             "arm1", {"arm2", "arm3"});
      },
      "arm2", out, true);
  const auto arm3 = read_json(out / "arm3.json");
  EXPECT_GE(arm3["dropped"]["impersonating"].get<int>(), 10) << arm3.dump(2);
  expect_undisturbed(out, "impersonating");
  const auto coordinator = read_json(out / "coordinator.json");
  EXPECT_GE(coordinator["dropped"]["impersonating"].get<int>(), 10) << coordinator.dump(2);
  const std::string log = slurp(out / "coordinator.log");
  EXPECT_EQ(log.find("agent arm2 restarted"), std::string::npos) << log;
  EXPECT_EQ(log.find("1.000e+03"), std::string::npos) << "a forged sync error reached the coordinator's view:\n" << log;
  EXPECT_NE(log.find("named another robot than the one whose partition they came by"), std::string::npos) << log;
}

TEST(Security, AnAgentWhosePermissionsNameAnotherRobotCannotPublishAsIt) {
  const auto out = fresh_dir("sec-perm");
  const auto file = secured_swarm(out, "sec-perm", 174, 2.0);
  // arm2's credentials replaced by arm1's: a valid identity, permissions for arm1's partition.
  for (const char* f : {"cert.pem", "key.pem", "permissions.p7s"}) {
    fs::copy_file(out / "creds/arm1" / f, out / "creds/arm2" / f, fs::copy_options::overwrite_existing);
  }
  Process agent(ROBOSYNC_AGENT_BIN, {"--swarm", file.string(), "--robot", "arm2", "--out", out.string()}, out / "arm2.log");
  EXPECT_EQ(agent.wait(30), 1) << agent.output();
  EXPECT_NE(agent.output().find("refused a writer on robosync_state in partition(s) [" + unique_name("sec-perm") + ".arm2]"),
            std::string::npos)
      << agent.output();
  EXPECT_NE(agent.output().find("permissions do not grant it"), std::string::npos) << agent.output();
}

TEST(Security, AnExpiredCertificateIsRefusedWithAClearMessage) {
  const auto out = fresh_dir("sec-expired");
  const auto file = secured_swarm(out, "sec-expired", 175, 2.0, " --not-before 2020-01-01 --not-after 2020-01-02");
  Process agent(ROBOSYNC_AGENT_BIN, {"--swarm", file.string(), "--robot", "arm1", "--out", out.string()}, out / "arm1.log");
  EXPECT_EQ(agent.wait(30), 1) << agent.output();
  EXPECT_NE(agent.output().find("creds/arm1/cert.pem: certificate has expired (not after Jan  2 00:00:00 2020 GMT)"),
            std::string::npos)
      << agent.output();
  // launch says it once, before starting anything.
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", (out / "run").string(), "--no-plots"}, out / "launch.log");
  EXPECT_EQ(launch.wait(30), 1) << launch.output();
  EXPECT_NE(launch.output().find("certificate has expired"), std::string::npos) << launch.output();
  EXPECT_FALSE(fs::exists(out / "run/arm1.log")) << "launch started agents with credentials it knew were bad";
}

TEST(Security, AnIdentityThatExpiresWithinTheRunIsRefusedUntilRenewed) {
  // Identities valid for an hour, a two-hour run: refused at the start with the date, by the
  // agent and by launch, until `security renew` gives them a longer life.
  const auto out = fresh_dir("sec-renew");
  const auto file = secured_swarm(out, "sec-renew", 178, 7200.0, " --valid-for 1h");
  Process agent(ROBOSYNC_AGENT_BIN, {"--swarm", file.string(), "--robot", "arm1", "--out", out.string()}, out / "arm1.log");
  EXPECT_EQ(agent.wait(30), 1) << agent.output();
  EXPECT_NE(agent.output().find("creds/arm1/cert.pem: valid until "), std::string::npos) << agent.output();
  EXPECT_NE(agent.output().find("UTC, before the end of the run, which needs it for 7200 s"), std::string::npos)
      << agent.output();
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", (out / "run").string(), "--no-plots"}, out / "launch.log");
  EXPECT_EQ(launch.wait(30), 1) << launch.output();
  EXPECT_NE(launch.output().find("before the end of the run"), std::string::npos) << launch.output();

  const auto renew = run_command(std::string(ROBOSYNC_BIN) + " security renew " + file.string() + " --out " +
                                 (out / "creds").string() + " --robot arm1 --valid-for 3d");
  ASSERT_EQ(renew.exit_code, 0) << renew.output;
  EXPECT_NE(renew.output.find("renewed 1 of 5 participants"), std::string::npos) << renew.output;
  Process renewed(ROBOSYNC_AGENT_BIN, {"--swarm", file.string(), "--robot", "arm1", "--out", out.string()}, out / "arm1-renewed.log");
  EXPECT_TRUE(renewed.wait_for_output("incarnation", 30)) << renewed.output();
  renewed.kill(SIGKILL);
  (void)renewed.wait(10);
  // arm2 was not renewed: still refused.
  Process arm2(ROBOSYNC_AGENT_BIN, {"--swarm", file.string(), "--robot", "arm2", "--out", out.string()}, out / "arm2.log");
  EXPECT_EQ(arm2.wait(30), 1) << arm2.output();
  EXPECT_NE(arm2.output().find("creds/arm2/cert.pem: valid until "), std::string::npos) << arm2.output();
}

TEST(Security, ACertificateFromAForeignCaIsRefusedWithAClearMessage) {
  const auto out = fresh_dir("sec-foreign-ca");
  const auto file = secured_swarm(out, "sec-foreign-ca", 176, 2.0);
  const auto foreign = foreign_credentials(out, file);
  for (const char* f : {"cert.pem", "key.pem"}) {
    fs::copy_file(foreign / "arm1" / f, out / "creds/arm1" / f, fs::copy_options::overwrite_existing);
  }
  Process agent(ROBOSYNC_AGENT_BIN, {"--swarm", file.string(), "--robot", "arm1", "--out", out.string()}, out / "arm1.log");
  EXPECT_EQ(agent.wait(30), 1) << agent.output();
  EXPECT_NE(agent.output().find("creds/arm1/cert.pem: unable to get local issuer certificate: issued by"), std::string::npos)
      << agent.output();
  EXPECT_NE(agent.output().find("not by the identity CA"), std::string::npos) << agent.output();
}

TEST(Security, ASecuredSwarmOnCycloneDdsConvergesUnderLaunch) {
  const auto out = fresh_dir("sec-cyclone");
  const auto file = secured_swarm(out, "sec-cyclone", 177, 4.0);
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", (out / "run").string(), "--no-plots", "--middleware", "cyclonedds"},
                 out / "launch.log");
  ASSERT_EQ(launch.wait(120), 0) << launch.output();
  const auto s = read_json(out / "run/summary.json");
  EXPECT_TRUE(s["secured"].get<bool>());
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-3) << launch.output();
  for (const auto& r : kRobots) {
    const auto j = read_json(out / "run" / (r + ".json"));
    EXPECT_EQ(j["middleware"], "cyclonedds");
    EXPECT_GT(j["samples_received"].get<int>(), 1000) << r;
  }
}

}  // namespace
}  // namespace robosync::testing
