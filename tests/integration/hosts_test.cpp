// Hosts whose clocks differ: every agent in a Linux time namespace of its own, its
// CLOCK_MONOTONIC tens of seconds ahead of or behind the coordinator's (as on hosts booted at
// different times), on loopback. Swarm time (docs/hosts.md) makes that difference irrelevant.

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "process_util.hpp"

namespace robosync::testing {
namespace {

/// The seconds this host has been up (a time namespace's monotonic clock cannot go below 0).
double uptime_s() {
  std::ifstream in("/proc/uptime");
  double up = 0.0;
  in >> up;
  return up;
}

/// Whether this process may make time namespaces (root or CAP_SYS_ADMIN, a kernel with them).
bool time_namespaces_work() {
  return run_command("unshare --time --fork --monotonic 5 true").exit_code == 0;
}

/// robosync-agent in a time namespace whose CLOCK_MONOTONIC reads `monotonic_offset_s` more than
/// this host's; the agent dies with the unshare process.
std::unique_ptr<Process> agent_on_a_host_booted_apart(const fs::path& file, const fs::path& out, const std::string& robot,
                                                     int monotonic_offset_s) {
  return std::make_unique<Process>(
      "/usr/bin/unshare",
      std::vector<std::string>{"--time", "--fork", "--kill-child", "--monotonic", std::to_string(monotonic_offset_s),
                               ROBOSYNC_AGENT_BIN, "--swarm", file.string(), "--robot", robot, "--out", out.string()},
      out / (robot + ".log"));
}

TEST(Hosts, AgentsWhoseMonotonicClocksDifferByTensOfSecondsStartTogetherAndConverge) {
  if (!time_namespaces_work()) GTEST_SKIP() << "no time namespaces here (unshare --time needs CAP_SYS_ADMIN)";
  if (uptime_s() < 60.0) GTEST_SKIP() << "the host booted less than 60 s ago: no room for a clock 40 s behind";
  const auto out = fresh_dir("clocks-apart");
  const auto file = test_swarm(out, "clocks-apart", 93, 4.0);
  // Arrange: the coordinator on this host's clock, arm1 40 s ahead (booted earlier), arm2 40 s
  // behind (booted later), arm3 on this host's clock.
  const std::vector<std::pair<std::string, int>> offsets{{"arm1", 40}, {"arm2", -40}, {"arm3", 0}};
  std::vector<std::unique_ptr<Process>> agents;
  for (const auto& [robot, offset] : offsets) agents.push_back(agent_on_a_host_booted_apart(file, out, robot, offset));
  Process coordinator(ROBOSYNC_COORDINATOR_BIN, {"--swarm", file.string(), "--out", out.string()}, out / "coordinator.log");

  // Act
  for (std::size_t i = 0; i < agents.size(); ++i) EXPECT_EQ(agents[i]->wait(60), 0) << agents[i]->output();
  EXPECT_EQ(coordinator.wait(30), 0) << coordinator.output();

  // Assert: each host's loop ran on its own clock (the monotonic starts differ by the offsets),
  // every agent began at step 0 of the same swarm instant, and the swarm converged.
  std::map<std::string, nlohmann::json> report;
  for (const auto& [robot, offset] : offsets) report[robot] = read_json(out / (robot + ".json"));
  for (const auto& [robot, offset] : offsets) {
    const auto& r = report[robot];
    EXPECT_TRUE(r["completed"].get<bool>()) << robot;
    EXPECT_EQ(r["first_step"].get<long>(), 0) << robot << " joined late: the start was not one instant";
    EXPECT_EQ(r["start_swarm_time_ns"], report["arm3"]["start_swarm_time_ns"]) << robot;
    const double mono_ahead_s =
        static_cast<double>(r["start_time_ns"].get<std::int64_t>() - report["arm3"]["start_time_ns"].get<std::int64_t>()) * 1e-9;
    EXPECT_NEAR(mono_ahead_s, offset, 0.01) << robot << ": its monotonic clock was not the namespace's";
  }
  EXPECT_LT(max_q_difference(out / "arm1.csv", out / "arm2.csv", 2, 3.0, 4.1), 1e-3);
  EXPECT_LT(max_q_difference(out / "arm1.csv", out / "arm3.csv", 2, 3.0, 4.1), 1e-3);
}

TEST(Hosts, ALaunchPerHostRunsItsPartAndSummarizeMergesTheHostsFolders) {
  // Arrange: "host A" runs arm1 and the coordinator, "host B" arm2 and arm3, from the same swarm
  // file, each into its own folder (on one machine, so on loopback: the launch per host is what is
  // tested here, not the network between hosts).
  const auto out = fresh_dir("launch-per-host");
  const auto file = test_swarm(out, "launch-per-host", 94, 3.0);
  const auto host_a = out / "host-a";
  const auto host_b = out / "host-b";
  Process b(ROBOSYNC_BIN, {"launch", file.string(), "--robots", "arm2,arm3", "--no-coordinator", "--out", host_b.string()},
            out / "host-b.log");
  Process a(ROBOSYNC_BIN, {"launch", file.string(), "--robots", "arm1", "--coordinator", "--out", host_a.string()},
            out / "host-a.log");

  // Act
  ASSERT_EQ(a.wait(90), 0) << a.output();
  ASSERT_EQ(b.wait(90), 0) << b.output();
  const auto merged = out / "merged";
  const auto summarize = run_command(std::string(ROBOSYNC_BIN) + " summarize " + host_a.string() + " " + host_b.string() +
                                     " --swarm " + file.string() + " --out " + merged.string() + " --no-plots");

  // Assert: each host ran only its own processes, and the merged summary is the whole swarm's.
  ASSERT_EQ(summarize.exit_code, 0) << summarize.output;
  EXPECT_TRUE(fs::exists(host_a / "arm1.csv"));
  EXPECT_TRUE(fs::exists(host_a / "coordinator.json"));
  EXPECT_FALSE(fs::exists(host_a / "arm2.csv"));
  EXPECT_FALSE(fs::exists(host_b / "arm1.csv"));
  EXPECT_FALSE(fs::exists(host_b / "coordinator.json"));
  EXPECT_FALSE(fs::exists(host_a / "summary.json")) << "a part of the swarm writes no summary of the whole";
  EXPECT_NE(a.output().find("robosync summarize"), std::string::npos) << a.output();
  const auto s = read_json(merged / "summary.json");
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    EXPECT_TRUE(s["robots"][id]["completed"].get<bool>()) << id;
    EXPECT_EQ(s["robots"][id]["first_step"].get<long>(), 0) << id;
  }
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-3) << summarize.output;

  // A robot given by two hosts' folders is refused, naming it.
  const auto twice = run_command(std::string(ROBOSYNC_BIN) + " summarize " + host_a.string() + " " + merged.string() +
                                 " --swarm " + file.string() + " --out " + (out / "twice").string());
  EXPECT_NE(twice.exit_code, 0);
  EXPECT_NE(twice.output.find("arm1.csv is in more than one of"), std::string::npos) << twice.output;
}

TEST(Hosts, ALaunchOfSomeRobotsMustSayWhetherItRunsTheCoordinator) {
  const auto out = fresh_dir("launch-which");
  const auto file = test_swarm(out, "launch-which", 95, 1.0);
  const auto r = run_command(std::string(ROBOSYNC_BIN) + " launch " + file.string() + " --robots arm1 --out " +
                             (out / "run").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--coordinator on exactly one host"), std::string::npos) << r.output;
  const auto bad = run_command(std::string(ROBOSYNC_BIN) + " launch " + file.string() +
                               " --robots arm9 --no-coordinator --out " + (out / "run").string());
  EXPECT_NE(bad.output.find("no robot 'arm9'"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace robosync::testing
