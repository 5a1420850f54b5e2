// The distributed runtime with real processes on real Fast DDS participants: launch, faults
// (SIGKILL of an agent and of the coordinator), two swarms side by side, hostile samples.
// Every test uses its own DDS domain, is bounded in time and kills what it started.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "process_util.hpp"
#include "robosync/transport/dds.hpp"
#include "robosync/transport/fastdds.hpp"

namespace robosync::testing {
namespace {

const fs::path kSource = ROBOSYNC_SOURCE_DIR;

/// Coordinator and agents of a swarm file, started by hand (as on several hosts).
struct Swarm {
  Swarm(const fs::path& file, const fs::path& out, const std::vector<std::string>& robots) : out_(out) {
    for (const auto& r : robots) {
      agents.push_back(std::make_unique<Process>(ROBOSYNC_AGENT_BIN,
                                                 std::vector<std::string>{"--swarm", file.string(), "--robot", r, "--out", out.string()},
                                                 out / (r + ".log")));
    }
    coordinator = std::make_unique<Process>(ROBOSYNC_COORDINATOR_BIN, std::vector<std::string>{"--swarm", file.string()},
                                            out / "coordinator.log");
  }
  fs::path out_;
  std::vector<std::unique_ptr<Process>> agents;
  std::unique_ptr<Process> coordinator;
};

double seconds_into_run(const nlohmann::json& report, std::int64_t monotonic) {
  return static_cast<double>(monotonic - report["start_time_ns"].get<std::int64_t>()) * 1e-9;
}

TEST(Processes, LaunchRunsTheDemoSwarmAndAgreesWithSim) {
  const auto out = fresh_dir("launch");
  const auto file = unique_copy(kSource / "config/three-arms-pdplus.yaml", out);
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", (out / "run").string(), "--domain", "61", "--no-plots"},
                 out / "launch.log");
  ASSERT_EQ(launch.wait(120), 0) << launch.output();

  const auto run = out / "run";
  const auto s = read_json(run / "summary.json");
  EXPECT_EQ(s["mode"], "launch");
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-3) << launch.output();
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    const auto& r = s["robots"][id];
    EXPECT_GT(r["pid"].get<int>(), 0) << id;
    EXPECT_TRUE(r.contains("overruns")) << id;
    EXPECT_GT(r["samples_received"].get<long>(), 15000) << id;  // two peers at 1 kHz for 10 s
    EXPECT_TRUE(r.contains("samples_lost")) << id;
    for (const char* k : {"p50", "p99", "max"}) EXPECT_GT(r["peer_age_us"][k].get<double>(), 0.0) << id << " " << k;
    EXPECT_TRUE(r["completed"].get<bool>()) << id;
  }

  // The same swarm in virtual time: the trajectories agree within the documented tolerance
  // (docs/dds.md): the two runs differ only by the network's timing.
  const auto sim_out = fresh_dir("launch-sim");
  Process sim(ROBOSYNC_BIN, {"sim", "-q", "--no-plots", (kSource / "config/three-arms-pdplus.yaml").string(), "--out",
                             sim_out.string()},
              sim_out / "sim.log");
  ASSERT_EQ(sim.wait(60), 0);
  for (const std::string id : {"arm1", "arm2", "arm3"}) {
    EXPECT_EQ(data_rows(run / (id + ".csv")), 1001U) << id;
    EXPECT_LT(max_q_difference(sim_out / (id + ".csv"), run / (id + ".csv"), 2, 0.0, 1e9), 1e-2)
        << id << ": max |q_sim - q_launch| over the run";
  }
}

/// Launches a mixed-vendor swarm file and checks it converges with each agent on its vendor.
void expect_mixed_vendor_swarm_converges(const fs::path& file, const fs::path& out, int domain,
                                         const std::map<std::string, std::string>& vendor) {
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", out.string(), "--domain", std::to_string(domain), "--no-plots"},
                 out / "launch.log");
  ASSERT_EQ(launch.wait(120), 0) << launch.output();
  const auto s = read_json(out / "summary.json");
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-3) << launch.output();
  for (const auto& [id, mw] : vendor) {
    const auto r = read_json(out / (id + ".json"));
    EXPECT_EQ(r["middleware"], mw) << id;
    EXPECT_TRUE(r["completed"].get<bool>()) << id;
    EXPECT_GT(r["samples_received"].get<long>(), 6000) << id << ": two peers at 500 Hz for 8 s";
    // Peer sample age, same- vs cross-vendor pairs (reported, not asserted: docs/dds.md).
    for (const auto& [peer, age] : r["peer_age_us_by_peer"].items()) {
      std::printf("peer age %s (%s) <- %s (%s): p50 %.1f us, p99 %.1f us\n", id.c_str(), mw.c_str(), peer.c_str(),
                  vendor.at(peer).c_str(), age["p50"].get<double>(), age["p99"].get<double>());
    }
  }
}

TEST(Processes, AMixedVendorSwarmSynchronizesOverRtps) {
  // config/mixed-vendor.yaml: coordinator and arm1 on Fast DDS, arm2 and arm3 on Cyclone DDS.
  const auto dir = fresh_dir("mixed-vendor");
  expect_mixed_vendor_swarm_converges(unique_copy(kSource / "config/mixed-vendor.yaml", dir), dir / "run", 69,
                                      {{"arm1", "fastdds"}, {"arm2", "cyclonedds"}, {"arm3", "cyclonedds"}});
}

TEST(Processes, AMixedVendorSwarmWithTheCoordinatorOnCycloneSynchronizes) {
  // The same file with the vendors swapped: coordinator and arm1 on Cyclone, arm2 and arm3 on Fast DDS.
  const auto out = fresh_dir("mixed-vendor-swapped");
  std::string text = slurp(kSource / "config/mixed-vendor.yaml");
  for (std::size_t p = 0; (p = text.find("middleware: cyclonedds", p)) != std::string::npos;) text.replace(p, 22, "middleware: @");
  for (std::size_t p = 0; (p = text.find("middleware: fastdds", p)) != std::string::npos;) text.replace(p, 19, "middleware: cyclonedds");
  for (std::size_t p = 0; (p = text.find("middleware: @", p)) != std::string::npos;) text.replace(p, 13, "middleware: fastdds");
  text.replace(text.find("name: mixed-vendor"), 18, "name: " + unique_name("mixed-swapped"));
  const fs::path file = out / "swapped.yaml";
  std::ofstream(file) << text;
  expect_mixed_vendor_swarm_converges(file, out / "run", 70,
                                      {{"arm1", "cyclonedds"}, {"arm2", "fastdds"}, {"arm3", "fastdds"}});
}

TEST(Processes, AKilledAgentIsDroppedWithinALeaseAndRejoinsWhenRestarted) {
  const auto out = fresh_dir("kill-agent");
  const double lease = 0.2;
  const auto file = test_swarm(out, "kill-agent", 62, 8.0, lease);
  Swarm swarm(file, out, {"arm1", "arm2", "arm3"});
  ASSERT_TRUE(swarm.coordinator->wait_for_output("starts in", 40)) << swarm.coordinator->output();
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));

  swarm.agents[1]->kill(SIGKILL);
  const std::int64_t killed_at = monotonic_ns();
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  const auto out2 = out / "restarted";
  fs::create_directories(out2);
  Process restarted(ROBOSYNC_AGENT_BIN, {"--swarm", file.string(), "--robot", "arm2", "--out", out2.string()},
                    out2 / "arm2.log");

  EXPECT_EQ(swarm.agents[0]->wait(30), 0) << swarm.agents[0]->output();
  EXPECT_EQ(swarm.agents[2]->wait(30), 0) << swarm.agents[2]->output();
  EXPECT_EQ(restarted.wait(30), 0) << restarted.output();
  EXPECT_EQ(swarm.coordinator->wait(30), 0) << swarm.coordinator->output();

  const auto arm1 = read_json(out / "arm1.json");
  const double kill_t = seconds_into_run(arm1, killed_at);
  double left_t = -1, rejoined_t = -1;
  for (const auto& e : arm1["peer_events"]) {
    if (e["peer"] != "arm2") continue;
    if (e["event"] == "left" && left_t < 0 && e["t"].get<double>() > 1.0) left_t = e["t"].get<double>();
    if (e["event"] == "joined" && left_t > 0) rejoined_t = e["t"].get<double>();
  }
  ASSERT_GT(left_t, 0) << arm1.dump(2);
  EXPECT_LE(left_t - kill_t, lease + kTestPeriod + 0.05) << "detected after lease + one period (+50 ms of scheduling)";
  EXPECT_GT(rejoined_t, left_t);
  EXPECT_GE(arm1["peers_restarted"].get<int>(), 1);

  const auto arm2 = read_json(out2 / "arm2.json");
  EXPECT_GT(arm2["first_step"].get<long>(), 0) << "the restarted agent joined the run under way";
  EXPECT_TRUE(arm2["completed"].get<bool>());
  // The swarm converges again: arm1 and the restarted arm2 agree over the last second.
  EXPECT_LT(max_q_difference(out / "arm1.csv", out2 / "arm2.csv", 2, 7.0, 8.1), 1e-3);
  EXPECT_LT(max_q_difference(out / "arm1.csv", out / "arm3.csv", 2, 7.0, 8.1), 1e-3);
  EXPECT_NE(swarm.coordinator->output().find("agent arm2 lost"), std::string::npos) << swarm.coordinator->output();
}

TEST(Processes, AgentsLosingTheCoordinatorFinishTheTrajectoryWithoutAJump) {
  const auto out = fresh_dir("kill-coordinator");
  const auto file = test_swarm(out, "kill-coordinator", 63, 6.0);
  Swarm swarm(file, out, {"arm1", "arm2", "arm3"});
  ASSERT_TRUE(swarm.coordinator->wait_for_output("starts in", 40)) << swarm.coordinator->output();
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));

  swarm.coordinator->kill(SIGKILL);
  const std::int64_t killed_at = monotonic_ns();

  for (std::size_t i = 0; i < 3; ++i) {
    const std::string id = "arm" + std::to_string(i + 1);
    ASSERT_EQ(swarm.agents[i]->wait(30), 0) << swarm.agents[i]->output();
    const auto r = read_json(out / (id + ".json"));
    EXPECT_TRUE(r["completed"].get<bool>()) << id;
    EXPECT_GE(r["coordinator_lost"].get<int>(), 1) << id;
    EXPECT_GT(r["desired_fallbacks"].get<long>(), 1000) << id << ": followed its own copy of q_d";
    const double kill_t = seconds_into_run(r, killed_at);
    // No jump and no runaway: tracking stays small from the loss to the end (a jump to a stale or
    // missing q_d would be tenths of a radian; what is left is the scheduler's lateness).
    EXPECT_LT(max_value(out / (id + ".csv"), "tracking_error", kill_t, 1e9), 2e-2) << id;
    EXPECT_LT(last_value(out / (id + ".csv"), "tracking_error"), 5e-3) << id;
  }
}

TEST(Processes, ARestartedCoordinatorResumesTheRunAndAnotherStopsIt) {
  const auto out = fresh_dir("resume");
  const auto file = test_swarm(out, "resume", 67, 8.0);
  Swarm swarm(file, out, {"arm1", "arm2", "arm3"});
  ASSERT_TRUE(swarm.coordinator->wait_for_output("starts in", 40)) << swarm.coordinator->output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  swarm.coordinator->kill(SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));

  Process resumed(ROBOSYNC_COORDINATOR_BIN, {"--swarm", file.string(), "--resume"}, out / "resumed.log");
  ASSERT_TRUE(resumed.wait_for_output("resuming run", 20)) << resumed.output();
  ASSERT_TRUE(swarm.agents[0]->wait_for_output("coordinator back", 10)) << swarm.agents[0]->output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  Process stopper(ROBOSYNC_COORDINATOR_BIN, {"--swarm", file.string(), "--stop"}, out / "stopper.log");
  EXPECT_EQ(stopper.wait(20), 0) << stopper.output();

  for (std::size_t i = 0; i < 3; ++i) {
    const std::string id = "arm" + std::to_string(i + 1);
    ASSERT_EQ(swarm.agents[i]->wait(20), 0) << swarm.agents[i]->output();
    const auto r = read_json(out / (id + ".json"));
    EXPECT_FALSE(r["completed"].get<bool>()) << id << ": stopped before the end";
    EXPECT_LT(r["steps"].get<long>(), 4000) << id;
    EXPECT_GE(r["coordinator_lost"].get<int>(), 1) << id;
  }
  EXPECT_EQ(resumed.wait(20), 0) << resumed.output();
}

TEST(Processes, ARestartedCoordinatorResumesARunWhoseAgentsAllMadeASafeStop) {
  // Every arm may not pass q1 = 0.45 rad, which the demo trajectory exceeds: each stops itself and
  // holds its arm until the run's end. It is still in the run: a coordinator restarted then must
  // take it over (and the agent restarted later must get its start command from it).
  const auto out = fresh_dir("resume-stopped");
  auto file = test_swarm(out, "resume-stopped", 71, 8.0);
  insert_after(file, "defaults:\n", "  limits: {q_max: [0.45, .inf]}\n");
  Swarm swarm(file, out, {"arm1", "arm2", "arm3"});
  for (auto& a : swarm.agents) ASSERT_TRUE(a->wait_for_output("holding the arm at rest", 40)) << a->output();
  swarm.coordinator->kill(SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));

  Process resumed(ROBOSYNC_COORDINATOR_BIN, {"--swarm", file.string(), "--resume"}, out / "resumed.log");
  ASSERT_TRUE(resumed.wait_for_output("resuming run", 20)) << resumed.output();
  EXPECT_EQ(resumed.wait(30), 0) << resumed.output();
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_EQ(swarm.agents[i]->wait(20), 0) << swarm.agents[i]->output();
    const auto r = read_json(out / ("arm" + std::to_string(i + 1) + ".json"));
    EXPECT_TRUE(r["completed"].get<bool>()) << "held until the run ended";
  }
}

TEST(Processes, CtrlCOnLaunchStopsEveryProcessWithItsFilesWritten) {
  const auto out = fresh_dir("sigint");
  const auto file = test_swarm(out, "sigint", 68, 30.0);
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", (out / "run").string(), "--no-plots"}, out / "launch.log");
  ASSERT_TRUE(launch.wait_for_output("starts in", 40)) << launch.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));

  launch.kill(SIGINT);

  EXPECT_EQ(launch.wait(30), 130) << launch.output();
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    const auto r = read_json(out / "run" / (std::string(id) + ".json"));
    EXPECT_FALSE(r["completed"].get<bool>()) << id;
    EXPECT_GT(r["steps"].get<long>(), 500) << id;
    EXPECT_TRUE(std::isfinite(last_value(out / "run" / (std::string(id) + ".csv"), "q1"))) << id << ": the CSV ends in a whole row";
  }
}

TEST(Processes, TwoSwarmsOnDifferentDomainsDoNotInterfere) {
  const auto dir = fresh_dir("two-swarms");
  const auto a = test_swarm(dir, "swarm-a", 64, 5.0);
  const auto b = test_swarm(dir, "swarm-b", 65, 5.0);
  Process la(ROBOSYNC_BIN, {"launch", a.string(), "--out", (dir / "a").string(), "--no-plots"}, dir / "a.log");
  Process lb(ROBOSYNC_BIN, {"launch", b.string(), "--out", (dir / "b").string(), "--no-plots"}, dir / "b.log");
  ASSERT_EQ(la.wait(90), 0) << la.output();
  ASSERT_EQ(lb.wait(90), 0) << lb.output();
  for (const char* d : {"a", "b"}) {
    const auto s = read_json(dir / d / "summary.json");
    EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-2) << d << ": six agents and two coordinators share 2 cores";
    for (const auto& [id, r] : s["robots"].items()) {
      EXPECT_EQ(r["dropped"]["unknown_robot"].get<int>(), 0) << d << " " << id;
      EXPECT_EQ(r["peers_restarted"].get<int>(), 0) << d << " " << id << ": saw the other swarm's arm";
    }
  }
}

TEST(Processes, AMalformedSampleFromAnotherParticipantIsDroppedAndCounted) {
  const auto out = fresh_dir("malformed");
  const int domain = 66;
  const auto file = test_swarm(out, "malformed", domain, 5.0);
  Swarm swarm(file, out, {"arm1", "arm2", "arm3"});
  ASSERT_TRUE(swarm.coordinator->wait_for_output("starts in", 40)) << swarm.coordinator->output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));

  transport::DdsConfig cfg;
  cfg.domain_id = domain;
  cfg.partition = unique_name("malformed");
  cfg.lease_s = 0.2;  // as the swarm's: a writer offering a longer lease would not match its readers
  cfg.state_deadline_s = 5 * kTestPeriod;  // likewise its deadline
  // The swarm's layout (per-robot partitions): only what is written in arm2's partition reaches
  // arm2's peers, so the intruder writes there, as arm2 and as a stranger.
  cfg.robot_partitions = true;
  cfg.robots = {"arm1", "arm2", "arm3"};
  auto intruder = transport::make_fastdds_agent(cfg, "arm2", {});
  transport::StateMessage m;
  m.incarnation = 7;
  for (int k = 1; k <= 100; ++k) {
    m.sequence = static_cast<std::uint64_t>(k);
    m.source_time = swarm_time_ns();
    const int kind = k % 3;
    m.robot_id = kind == 2 ? "ghost" : "arm2";
    m.q = Eigen::VectorXd::Constant(kind == 1 ? 3 : 2, kind == 0 ? std::nan("") : 0.1);
    m.qd = Eigen::VectorXd::Zero(m.q.size());
    m.qdd = Eigen::VectorXd::Zero(m.q.size());
    intruder->publish_state(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  for (auto& a : swarm.agents) ASSERT_EQ(a->wait(30), 0) << a->output();
  EXPECT_EQ(swarm.coordinator->wait(30), 0);
  const auto arm1 = read_json(out / "arm1.json");
  // Claiming the live arm2's id, its samples (NaN or of the wrong size) are a second writer's:
  // refused before their content is even looked at. Each content check against a peer that
  // owns its id: hardening_test.cpp.
  EXPECT_GE(arm1["dropped"]["duplicate_id"].get<int>(), 1) << arm1.dump(2);
  EXPECT_EQ(arm1["duplicate_ids"], nlohmann::json::array({"arm2"})) << arm1.dump(2);
  EXPECT_GE(arm1["dropped"]["unknown_robot"].get<int>(), 1) << arm1.dump(2);
  EXPECT_EQ(arm1["controller_faults"].get<int>(), 0);
  EXPECT_LT(max_q_difference(out / "arm1.csv", out / "arm2.csv", 2, 4.0, 5.1), 1e-3) << "the swarm was not upset";
}

}  // namespace
}  // namespace robosync::testing
