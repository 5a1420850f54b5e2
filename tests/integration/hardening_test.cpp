// Hostile and broken input against real agent processes on Fast DDS: a peer sending every kind
// of bad sample, a second writer claiming a running robot's id, a robot leaving its limits, a
// full disk, an agent aborted mid-run.
// Every test uses its own DDS domain (180-189), is bounded in time and kills what it started.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <cmath>
#include <limits>
#include <thread>

#include "process_util.hpp"
#include "robosync/transport/dds.hpp"
#include "robosync/transport/fastdds.hpp"

namespace robosync::testing {
namespace {

const fs::path kSource = ROBOSYNC_SOURCE_DIR;
/// The process tests' 500 Hz (kTestPeriod): the demo's PD+ gains need it (at 200 Hz the
/// sampled loop itself is unstable; the agents then stop themselves, state_not_finite).
constexpr double kPeriod = kTestPeriod;

fs::path swarm_file(const fs::path& dir, const std::string& name, int domain, double duration) {
  return test_swarm(dir, name, domain, duration);
}

transport::DdsConfig intruder_config(int domain, const std::string& swarm) {
  transport::DdsConfig cfg;
  cfg.domain_id = domain;
  cfg.partition = unique_name(swarm);
  cfg.lease_s = 0.2;                       // as the swarm's: a longer offered lease would not match
  cfg.state_deadline_s = 5 * kPeriod;      // likewise its deadline
  // The swarm's state layout (dds.state_layout per_robot): a robot is heard only in its own
  // partition, so a participant speaking as one writes there.
  cfg.robot_partitions = true;
  cfg.robots = {"arm1", "arm2", "arm3"};
  return cfg;
}

/// Plays robot arm3 of a swarm whose arm1 and arm2 are real agents: reports itself ready,
/// publishes the coordinator's q_d as its state (a perfect tracker: the coupling is undisturbed;
/// echoing a real agent's state back to it would couple it to itself) and, while `hostile`, sends
/// one bad sample of each kind in turn, pausing after each so that the agents' next steps see it
/// (they read the newest sample only: one superseded within a period is never a candidate).
class HostilePeer {
 public:
  HostilePeer(int domain, const std::string& swarm)
      : ep_(transport::make_fastdds_agent(intruder_config(domain, swarm), "arm3", {"arm1", "arm2"})),
        thread_([this] { run(); }) {
    ep_->answer_clock_probes(clock_, kIncarnation);  // as an agent does: else the coordinator refuses to start
  }
  ~HostilePeer() {
    stop_ = true;
    thread_.join();
  }
  std::atomic<bool> hostile{false};
  std::atomic<int> bad_sent{0};

 private:
  void run() {
    transport::StateMessage m;
    transport::DesiredMessage desired;
    m.robot_id = "arm3";
    m.incarnation = kIncarnation;
    transport::AgentStatus status;
    status.robot_id = "arm3";
    status.incarnation = m.incarnation;
    m.q = m.qd = m.qdd = Eigen::VectorXd::Zero(2);
    int kind = 0;
    while (!stop_) {
      const auto now = swarm_time_ns();
      if (ep_->latest_desired(desired) && desired.q.size() == 2) {
        m.q = desired.q;
        m.qd = desired.qd;
        m.qdd = desired.qdd;
      }
      transport::RunCommand cmd;
      const bool started = ep_->latest_command(cmd);
      status.time = now;
      status.phase = started ? transport::AgentPhase::Running : transport::AgentPhase::Ready;
      status.run_id = started ? cmd.run_id : 0;
      ep_->publish_status(status);
      m.sequence += 1;
      m.source_time = now;
      if (!hostile) {
        ep_->publish_state(m);
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        continue;
      }
      transport::StateMessage bad = m;
      switch (kind++ % 6) {
        case 0: bad.q[1] = std::numeric_limits<double>::quiet_NaN(); break;
        case 1: bad.qd[0] = 1e300; break;                           // finite, absurd
        case 2: bad.q = Eigen::VectorXd::Zero(3); break;             // wrong dimension
        case 3: bad.source_time = now - 1'000'000'000; break;        // a second old on arrival
        case 4: bad.source_time = now + 1'000'000'000; break;        // a second in the future
        case 5: bad.sequence = m.sequence - 20; break;               // replayed
      }
      ep_->publish_state(bad);
      ++bad_sent;
      std::this_thread::sleep_for(std::chrono::milliseconds(25));  // several agent periods
      m.sequence += 1;
      m.source_time = swarm_time_ns();
      ep_->publish_state(m);  // a good one again, so the peer stays in the coupling
      std::this_thread::sleep_for(std::chrono::milliseconds(15));
    }
  }

  /// Swarm time as a robosync process on this host reads it (the clock probes' stamps).
  class WallClock final : public transport::Clock {
   public:
    [[nodiscard]] transport::TimeNs now() const noexcept override { return swarm_time_ns(); }
  };
  static constexpr std::uint64_t kIncarnation = 0xbad;
  WallClock clock_;  // before ep_: the endpoint's threads read it until the endpoint is gone
  std::unique_ptr<transport::AgentEndpoint> ep_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(Hardening, EveryKindOfBadPeerSampleIsDroppedAndCountedByReasonAndNeverUsed) {
  const auto out = fresh_dir("hostile");
  const int domain = 180;
  const auto file = swarm_file(out, "hostile", domain, 6.0);
  HostilePeer arm3(domain, "hostile");
  std::vector<std::unique_ptr<Process>> agents;
  for (const char* r : {"arm1", "arm2"}) {
    agents.push_back(std::make_unique<Process>(
        ROBOSYNC_AGENT_BIN, std::vector<std::string>{"--swarm", file.string(), "--robot", r, "--out", out.string()},
        out / (std::string(r) + ".log")));
  }
  Process coordinator(ROBOSYNC_COORDINATOR_BIN, {"--swarm", file.string()}, out / "coordinator.log");
  ASSERT_TRUE(coordinator.wait_for_output("starts in", 40)) << coordinator.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));

  arm3.hostile = true;
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  arm3.hostile = false;

  for (auto& a : agents) ASSERT_EQ(a->wait(30), 0) << a->output();
  EXPECT_EQ(coordinator.wait(30), 0) << coordinator.output();
  ASSERT_GE(arm3.bad_sent.load(), 30);
  for (const char* id : {"arm1", "arm2"}) {
    const auto r = read_json(out / (std::string(id) + ".json"));
    const auto& d = r["dropped"];
    for (const char* reason : {"nonfinite", "out_of_range", "dimension", "stale", "future", "backwards"}) {
      EXPECT_GE(d[reason].get<int>(), 1) << id << " " << reason << ": " << d.dump();
    }
    EXPECT_EQ(d["duplicate_id"].get<int>(), 0) << id;
    EXPECT_FALSE(r["safe_stop"]["tripped"].get<bool>()) << id << ": a peer's garbage stopped the agent";
    EXPECT_EQ(r["controller_faults"].get<int>(), 0) << id;
    EXPECT_TRUE(r["completed"].get<bool>()) << id;
  }
  // Never used: the arms stayed together through the attack (a NaN or 1e300 in the coupling
  // would have thrown them apart or stopped them).
  EXPECT_LT(max_q_difference(out / "arm1.csv", out / "arm2.csv", 2, 2.5, 6.1), 1e-2);
}

TEST(Hardening, ASecondWriterClaimingARunningRobotsIdIsReportedAndNotAveraged) {
  const auto out = fresh_dir("duplicate-id");
  const int domain = 181;
  const auto file = swarm_file(out, "duplicate-id", domain, 6.0);
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", (out / "run").string(), "--no-plots"}, out / "launch.log");
  ASSERT_TRUE(launch.wait_for_output("starts in", 40)) << launch.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));

  // A twin (or an impostor) of arm2, far from where the real one is.
  auto twin = transport::make_fastdds_agent(intruder_config(domain, "duplicate-id"), "arm2", {});
  transport::StateMessage m;
  m.robot_id = "arm2";
  m.incarnation = 0xd0b1e;
  m.q = Eigen::VectorXd::Constant(2, 2.0);
  m.qd = m.qdd = Eigen::VectorXd::Zero(2);
  const auto from = monotonic_ns();
  while (monotonic_ns() - from < 2'000'000'000) {
    m.sequence += 1;
    m.source_time = swarm_time_ns();
    twin->publish_state(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

  ASSERT_EQ(launch.wait(60), 0) << launch.output();
  const auto s = read_json(out / "run" / "summary.json");
  EXPECT_GT(s["dropped"]["duplicate_id"].get<int>(), 100) << s["dropped"].dump();
  for (const char* id : {"arm1", "arm3"}) {
    const auto& r = s["robots"][id];
    EXPECT_EQ(r["duplicate_ids"], nlohmann::json::array({"arm2"})) << id;
    EXPECT_GT(r["dropped"]["duplicate_id"].get<int>(), 100) << id;
    // Not averaged: the twin's q = 2 never entered the coupling (its sample in place of arm2's
    // would make this agent's sync error, which it computes from the peer samples it uses, ~2).
    EXPECT_LT(max_value(out / "run" / (std::string(id) + ".csv"), "sync_error", 1.5, 10.0), 0.05) << id;
  }
  EXPECT_TRUE(s["converged"].get<bool>());
  EXPECT_NE(slurp(out / "run" / "arm1.log").find("two writers claim robot id 'arm2'"), std::string::npos);
}

TEST(Hardening, ARobotLeavingItsLimitsStopsItselfAndLaunchSaysWhichAndWhy) {
  const auto out = fresh_dir("safe-stop");
  auto file = swarm_file(out, "safe-stop", 182, 4.0);
  // arm2 may not pass q1 = 0.35 rad; the demo trajectory takes every arm beyond it.
  insert_after(file, "  - id: arm2\n", "    limits: {q_max: [0.35, .inf]}\n");
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", (out / "run").string(), "--no-plots"}, out / "launch.log");

  ASSERT_EQ(launch.wait(60), 0) << "a safe stop is not a crash:\n" << launch.output();

  const auto s = read_json(out / "run" / "summary.json");
  EXPECT_FALSE(s["converged"].get<bool>());
  ASSERT_EQ(s["safe_stops"].size(), 1U) << s["safe_stops"].dump();
  const auto& stop = s["safe_stops"][0];
  EXPECT_EQ(stop["robot"], "arm2");
  EXPECT_EQ(stop["reason"], "joint_limit");
  EXPECT_EQ(stop["joint"], 1);
  EXPECT_GT(stop["value"].get<double>(), 0.35);
  EXPECT_TRUE(s["robots"]["arm2"]["completed"].get<bool>()) << "it held until the run ended";
  EXPECT_NE(launch.output().find("arm2 made a safe stop"), std::string::npos) << launch.output();
  EXPECT_NE(slurp(out / "run" / "arm2.log").find("holding the arm at rest"), std::string::npos);
  // Held at rest: arm2's velocity is back near zero by the end.
  EXPECT_LT(std::abs(last_value(out / "run" / "arm2.csv", "dq1")), 1e-2);
}

TEST(Hardening, AFullDiskLosesLogRowsNotTheControlLoopAndTheSummarySaysSo) {
  // Arrange: the run's folder on a 1 MB tmpfs: the three CSVs (about 2.5 MB at 500 Hz for 4 s)
  // fill it a quarter into the run.
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  const auto out = fresh_dir("full-disk");
  auto file = swarm_file(out, "full-disk", 183, 4.0);
  std::string text = slurp(file);
  text.replace(text.find("log_every: 10"), 13, "log_every: 1 ");  // every step: the CSVs outgrow the disk
  std::ofstream(file) << text;
  const auto small = out / "small";
  const SmallDisk disk(small, "1m", "robosync-full-disk");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here: " << disk.error();
  const auto run = small / "run";

  // Act
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", run.string(), "--no-plots"}, out / "launch.log");
  const int code = launch.wait(120);

  // Assert: every agent ran its loop to the end, reported the first failed write once with the
  // path and errno, counted what it could not write, and the summary (in its reserved space) says so.
  EXPECT_EQ(code, 0) << launch.output();
  ASSERT_TRUE(fs::exists(run / "summary.json")) << launch.output();
  const auto s = read_json(run / "summary.json");
  std::uint64_t lost = 0;
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    const auto& r = s["robots"][id];
    EXPECT_TRUE(r["completed"].get<bool>()) << id << ": the control loop stopped";
    const auto& log = r["log"];
    EXPECT_GT(log["rows_written"].get<std::uint64_t>(), 0U) << id;
    lost += log["rows_lost"].get<std::uint64_t>();
    if (log["rows_lost"].get<std::uint64_t>() > 0) {
      EXPECT_NE(log["error"].get<std::string>().find(std::string(id) + ".csv: No space left on device (errno 28)"),
                std::string::npos)
          << log.dump();
      const std::string agent_log = slurp(run / (std::string(id) + ".log"));
      const auto first = agent_log.find("cannot write ");
      EXPECT_NE(first, std::string::npos) << agent_log;
      EXPECT_EQ(agent_log.find("cannot write " + (run / (std::string(id) + ".csv")).string(), first + 1), std::string::npos)
          << "reported more than once: " << agent_log;
    }
  }
  EXPECT_GT(lost, 0U) << "the disk never filled: make the tmpfs smaller";
  EXPECT_GT(s["compared_instants"].get<long>(), 100) << "the CSVs up to the full disk are readable";
}

TEST(Hardening, AnAgentAbortedMidRunIsRestartedAndRejoinsAsANewIncarnation) {
  // A vendor abort (Fast DDS 2.9.1's PDP.cpp assertion, docs/dds-topic-layout.md) ends in
  // SIGABRT: sent here by hand to arm2 mid-run, with `runtime: {restart: on-failure}`.
  const auto out = fresh_dir("abort-restart");
  auto file = swarm_file(out, "abort-restart", 184, 6.0);
  std::string text = slurp(file);
  text.replace(text.find("start_delay: 0.3}"), 17, "start_delay: 0.3, restart: on-failure}");
  std::ofstream(file) << text;
  const auto run = out / "run";
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", run.string(), "--no-plots"}, out / "launch.log");
  ASSERT_TRUE(launch.wait_for_output("starts in", 60)) << launch.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto pid = run_command("pgrep -f -- '--robot arm2 --out " + run.string() + "$'");
  ASSERT_EQ(pid.exit_code, 0) << pid.output;
  const pid_t victim = std::stoi(pid.output);
  ASSERT_EQ(::kill(victim, SIGABRT), 0);

  ASSERT_EQ(launch.wait(90), 0) << "a restarted agent is not a failed run:\n" << launch.output();
  EXPECT_NE(launch.output().find("arm2 (pid " + std::to_string(victim) + ") was killed by signal 6 (Aborted)"),
            std::string::npos)
      << launch.output();
  EXPECT_NE(launch.output().find("restarting it (restart: on-failure, 1 of 3)"), std::string::npos) << launch.output();
  const auto s = read_json(run / "summary.json");
  const auto& arm2 = s["robots"]["arm2"];
  ASSERT_EQ(arm2["restarts"].size(), 1U) << arm2.dump(2);
  EXPECT_EQ(arm2["restarts"][0]["pid"].get<int>(), victim);
  EXPECT_NE(arm2["restarts"][0]["cause"].get<std::string>().find("signal 6"), std::string::npos);
  EXPECT_TRUE(arm2["completed"].get<bool>()) << arm2.dump(2);
  EXPECT_TRUE(fs::exists(run / "arm2.1.log")) << "the dead incarnation's log is kept";
  EXPECT_TRUE(fs::exists(run / "arm2.1.csv"));
  EXPECT_NE(slurp(run / "arm2.log").find("joining run"), std::string::npos) << slurp(run / "arm2.log");
  // Its peers saw it go and come back as a new process.
  const auto arm1 = read_json(run / "arm1.json");
  EXPECT_GE(arm1["peers_restarted"].get<int>(), 1) << arm1.dump(2);
  EXPECT_TRUE(s["robots"]["arm1"]["restarts"].empty());
}

}  // namespace
}  // namespace robosync::testing
