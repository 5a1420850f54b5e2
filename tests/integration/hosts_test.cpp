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

}  // namespace
}  // namespace robosync::testing
