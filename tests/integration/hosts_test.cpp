// Hosts whose clocks differ: every agent in a Linux time namespace of its own, its
// CLOCK_MONOTONIC tens of seconds ahead of or behind the coordinator's (as on hosts booted at
// different times), on loopback. Swarm time (docs/hosts.md) makes that difference irrelevant.

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "process_util.hpp"

namespace robosync::testing {
namespace {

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

/// robosync-agent whose wall clock reads `offset_s` more than this host's (the hidden test
/// option; the agent refuses it without ROBOSYNC_TESTING=1, set by the caller).
std::unique_ptr<Process> agent_with_clock_offset(const fs::path& file, const fs::path& out, const std::string& robot,
                                                 double offset_s) {
  std::vector<std::string> args{"--swarm", file.string(), "--robot", robot, "--out", out.string()};
  if (offset_s != 0.0) args.insert(args.end(), {"--inject-clock-offset", std::to_string(offset_s)});
  return std::make_unique<Process>(ROBOSYNC_AGENT_BIN, args, out / (robot + ".log"));
}

/// ROBOSYNC_TESTING=1 for the processes a test starts, while it lives.
struct TestingEnvironment {
  TestingEnvironment() { ::setenv("ROBOSYNC_TESTING", "1", 1); }
  ~TestingEnvironment() { ::unsetenv("ROBOSYNC_TESTING"); }
};

TEST(Hosts, AnAgentWhoseClockIsBeyondTheToleranceIsRefusedBeforeTheStartNamingIt) {
  // Arrange: arm2's host 50 ms ahead in wall-clock time; the tolerance is one control period (2 ms).
  const TestingEnvironment testing;
  const auto out = fresh_dir("clock-refused");
  const auto file = test_swarm(out, "clock-refused", 96, 2.0);
  std::vector<std::unique_ptr<Process>> agents;
  for (const auto& [robot, offset] : std::vector<std::pair<std::string, double>>{{"arm1", 0.0}, {"arm2", 0.05}, {"arm3", 0.0}}) {
    agents.push_back(agent_with_clock_offset(file, out, robot, offset));
  }
  Process coordinator(ROBOSYNC_COORDINATOR_BIN, {"--swarm", file.string(), "--out", out.string()}, out / "coordinator.log");

  // Act
  const int code = coordinator.wait(60);

  // Assert: one line names the robot, its offset and what to do; no run was started.
  EXPECT_EQ(code, 5) << coordinator.output();
  const std::string log = coordinator.output();
  EXPECT_NE(log.find("refusing to start: arm2's clock is "), std::string::npos) << log;
  EXPECT_NE(log.find(" ms ahead of the coordinator's (± "), std::string::npos) << log;
  EXPECT_NE(log.find("beyond clock.tolerance 2.000 ms"), std::string::npos) << log;
  EXPECT_NE(log.find("chrony or ptp4l"), std::string::npos) << log;
  EXPECT_EQ(log.find("refusing to start: arm1"), std::string::npos) << log;
  EXPECT_EQ(log.find("starts in"), std::string::npos) << "a start command went out: " << log;
  const auto c = read_json(out / "coordinator.json");
  const auto& arm2 = c["agents"]["arm2"]["clock"];
  EXPECT_NEAR(arm2["offset_us"].get<double>(), 50'000.0, arm2["rtt_us"].get<double>()) << arm2.dump();
  for (auto& a : agents) a->kill(SIGTERM);
  for (auto& a : agents) EXPECT_GE(a->wait(20), 0) << a->output();
}

TEST(Hosts, ClockOffsetsWithinTheToleranceRunAndAreMeasuredWithinTheRoundTripOnBothVendors) {
  // Arrange: arm1 (Fast DDS) 8 ms ahead, arm3 (Cyclone DDS) 5 ms behind, arm2 on time; tolerance 20 ms.
  const TestingEnvironment testing;
  const auto out = fresh_dir("clock-within");
  auto file = test_swarm(out, "clock-within", 97, 2.0);
  std::string text = slurp(file);
  text.replace(text.find("  - id: arm3\n"), 13, "  - id: arm3\n    middleware: cyclonedds\n");
  std::ofstream(file) << text << "clock: {tolerance: 0.02}\n";
  const std::vector<std::pair<std::string, double>> injected{{"arm1", 0.008}, {"arm2", 0.0}, {"arm3", -0.005}};
  std::vector<std::unique_ptr<Process>> agents;
  for (const auto& [robot, offset] : injected) agents.push_back(agent_with_clock_offset(file, out, robot, offset));
  Process coordinator(ROBOSYNC_COORDINATOR_BIN, {"--swarm", file.string(), "--out", out.string()}, out / "coordinator.log");

  // Act
  for (auto& a : agents) EXPECT_EQ(a->wait(60), 0) << a->output();
  ASSERT_EQ(coordinator.wait(30), 0) << coordinator.output();
  const auto summarize = run_command(std::string(ROBOSYNC_BIN) + " summarize " + out.string() + " --swarm " + file.string() +
                                     " --out " + (out / "merged").string() + " --no-plots");
  ASSERT_EQ(summarize.exit_code, 0) << summarize.output;

  // Assert: every robot's estimate is the injected offset within its round trip, in the summary.
  const auto s = read_json(out / "merged" / "summary.json");
  for (const auto& [robot, offset] : injected) {
    const auto& clock = s["robots"][robot]["clock"];
    ASSERT_TRUE(clock["offset_us"].is_number()) << robot << ": " << clock.dump();
    EXPECT_NEAR(clock["offset_us"].get<double>(), offset * 1e6, std::max(clock["rtt_us"].get<double>(), 1.0)) << robot;
    EXPECT_GE(clock["samples"].get<int>(), 4) << robot;
    EXPECT_TRUE(s["robots"][robot]["completed"].get<bool>()) << robot;
  }
  EXPECT_NEAR(s["max_clock_offset_us"].get<double>(), 8000.0, 1000.0) << s["clock"].dump();
}

/// Two hosts on this machine: network namespaces joined by a veth pair, each with its own
/// loopback and one address on the link (10.231.<k>.1 and .2); removed when destroyed. Processes
/// run on a host with `ip netns exec`.
class TwoHosts {
 public:
  TwoHosts() {
    const std::string pid = std::to_string(::getpid());
    a_ = "rs-a-" + pid;
    b_ = "rs-b-" + pid;
    const std::string va = "rsa" + pid.substr(0, 11), vb = "rsb" + pid.substr(0, 11);
    veth_b_ = vb;
    const std::string net = "10.231." + std::to_string(::getpid() % 250) + ".";
    address_a_ = net + "1";
    address_b_ = net + "2";
    const auto r = run_command("ip netns add " + a_ + " && ip netns add " + b_ + " && ip link add " + va +
                               " type veth peer name " + vb + " && ip link set " + va + " netns " + a_ + " && ip link set " +
                               vb + " netns " + b_ + " && ip -n " + a_ + " addr add " + address_a_ + "/24 dev " + va +
                               " && ip -n " + b_ + " addr add " + address_b_ + "/24 dev " + vb + " && ip -n " + a_ +
                               " link set lo up && ip -n " + b_ + " link set lo up && ip -n " + a_ + " link set " + va +
                               " up && ip -n " + b_ + " link set " + vb + " up");
    ok_ = r.exit_code == 0;
    why_ = r.output;
  }
  ~TwoHosts() { (void)run_command("ip netns del " + a_ + " ; ip netns del " + b_); }
  TwoHosts(const TwoHosts&) = delete;
  TwoHosts& operator=(const TwoHosts&) = delete;

  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] const std::string& why() const { return why_; }
  [[nodiscard]] const std::string& address_a() const { return address_a_; }
  [[nodiscard]] const std::string& address_b() const { return address_b_; }
  /// argv that runs `command` on host A or B, its CLOCK_MONOTONIC `monotonic_offset_s` off this machine's.
  [[nodiscard]] std::vector<std::string> on(bool host_a, int monotonic_offset_s, const std::vector<std::string>& command) const {
    std::vector<std::string> argv{"netns", "exec", host_a ? a_ : b_, "unshare", "--time", "--fork", "--kill-child",
                                  "--monotonic", std::to_string(monotonic_offset_s)};
    argv.insert(argv.end(), command.begin(), command.end());
    return argv;
  }
  /// Packets host B received on its link to host A.
  [[nodiscard]] long packets_into_b() const {
    const auto r = run_command("ip netns exec " + b_ + " cat /sys/class/net/" + veth_b_ + "/statistics/rx_packets");
    return r.exit_code == 0 ? std::stol(r.output) : -1;
  }

 private:
  std::string a_, b_, veth_b_, address_a_, address_b_, why_;
  bool ok_ = false;
};

double worst(const nlohmann::json& summary, const char* key) {
  double w = 0.0;
  for (const auto& [id, r] : summary["robots"].items()) w = std::max(w, r[key].get<double>());
  return w;
}

TEST(Hosts, ASwarmOnTwoHostsWhoseMonotonicClocksDifferSynchronizesAsOnOne) {
  if (!time_namespaces_work()) GTEST_SKIP() << "no time namespaces here (unshare --time needs CAP_SYS_ADMIN)";
  if (uptime_s() < 60.0) GTEST_SKIP() << "the host booted less than 60 s ago: no room for a clock 30 s behind";
  const TwoHosts hosts;
  if (!hosts.ok()) GTEST_SKIP() << "cannot make network namespaces here (ip netns needs CAP_NET_ADMIN): " << hosts.why();
  // Arrange: one swarm file for both hosts: arm1 and the coordinator on A (its monotonic clock 30 s
  // behind this machine's), arm2 and arm3 on B (30 s ahead); and the same swarm on one host.
  const auto out = fresh_dir("two-hosts");
  const auto one_host_file = test_swarm(out, "one-host", 98, 4.0);
  auto file = test_swarm(out, "two-hosts", 99, 4.0);
  std::string text = slurp(file);
  for (const auto& [robot, address] : std::vector<std::pair<std::string, std::string>>{
           {"arm1", hosts.address_a()}, {"arm2", hosts.address_b()}, {"arm3", hosts.address_b()}}) {
    const std::string line = "  - id: " + robot + "\n";
    text.replace(text.find(line), line.size(), line + "    host: " + address + "\n");
  }
  std::ofstream(file) << text << "coordinator: {host: " << hosts.address_a() << "}\n";

  // Act: the one-host swarm before and after (the run-to-run noise of a loaded machine), and
  // between them a launch on each host (each starts what the file places on it).
  auto one_host = [&](const std::string& name) {
    Process one(ROBOSYNC_BIN, {"launch", one_host_file.string(), "--out", (out / name).string(), "--no-plots"},
                out / (name + ".log"));
    EXPECT_EQ(one.wait(120), 0) << one.output();
    return read_json(out / name / "summary.json");
  };
  const auto single_before = one_host("one-before");
  const long packets_before = hosts.packets_into_b();
  Process b("/usr/bin/ip", hosts.on(false, 30, {ROBOSYNC_BIN, "launch", file.string(), "--out", (out / "host-b").string()}),
            out / "host-b.log");
  Process a("/usr/bin/ip", hosts.on(true, -30, {ROBOSYNC_BIN, "launch", file.string(), "--out", (out / "host-a").string()}),
            out / "host-a.log");
  ASSERT_EQ(a.wait(120), 0) << a.output();
  ASSERT_EQ(b.wait(120), 0) << b.output();
  const long packets = hosts.packets_into_b() - packets_before;
  const auto summarize = run_command(std::string(ROBOSYNC_BIN) + " summarize " + (out / "host-a").string() + " " +
                                     (out / "host-b").string() + " --swarm " + file.string() + " --out " +
                                     (out / "merged").string() + " --no-plots");
  ASSERT_EQ(summarize.exit_code, 0) << summarize.output;
  const auto single_after = one_host("one-after");

  // Assert: each host ran its own part, over the link (not loopback), started together, converged,
  // and synchronized as well as the one-host swarm did (within the run-to-run noise).
  EXPECT_TRUE(fs::exists(out / "host-a" / "arm1.csv") && fs::exists(out / "host-a" / "coordinator.json"));
  EXPECT_TRUE(fs::exists(out / "host-b" / "arm2.csv") && fs::exists(out / "host-b" / "arm3.csv"));
  EXPECT_FALSE(fs::exists(out / "host-b" / "arm1.csv") || fs::exists(out / "host-b" / "coordinator.json"));
  EXPECT_GT(packets, 2000) << "arm1's states (500 Hz to two peers on B for 4 s) did not cross the link";
  const auto two = read_json(out / "merged" / "summary.json");
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    EXPECT_TRUE(two["robots"][id]["completed"].get<bool>()) << id;
    EXPECT_EQ(two["robots"][id]["first_step"].get<long>(), 0) << id << " did not start with the others";
  }
  const double mono_apart_s = static_cast<double>(two["robots"]["arm2"]["start_time_ns"].get<std::int64_t>() -
                                                  two["robots"]["arm1"]["start_time_ns"].get<std::int64_t>()) * 1e-9;
  EXPECT_NEAR(mono_apart_s, 60.0, 0.05) << "the hosts' monotonic clocks were not 60 s apart";
  EXPECT_TRUE(two["converged"].get<bool>()) << two.dump();
  // Within noise: inside the one-host runs' range, widened by 10 % of their mean.
  const double rms_two = worst(two, "rms_sync_error");
  const double one_a = worst(single_before, "rms_sync_error"), one_b = worst(single_after, "rms_sync_error");
  const double margin = 0.05 * (one_a + one_b);
  std::cout << "worst RMS sync error: two hosts " << rms_two << " rad, one host " << one_a << " (before) and " << one_b
            << " (after); max final sync error two hosts " << two["max_final_sync_error"] << ", one host "
            << single_before["max_final_sync_error"] << " / " << single_after["max_final_sync_error"] << "; " << packets
            << " packets into host B\n";
  EXPECT_GE(rms_two, std::min(one_a, one_b) - margin);
  EXPECT_LE(rms_two, std::max(one_a, one_b) + margin);
  EXPECT_LT(two["max_final_sync_error"].get<double>(), 1e-3);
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
