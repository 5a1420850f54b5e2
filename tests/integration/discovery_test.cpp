// Discovery beyond multicast, with real processes: a Fast DDS Discovery Server started by
// `robosync launch`, unicast peer lists (both vendors), a swarm in a network namespace whose
// firewall drops every multicast packet, and the vendors' own configuration (a Fast DDS XML
// profile, CYCLONEDDS_URI) taking effect. Domains 111-118, one per test.

#include <gtest/gtest.h>

#include <cstdlib>

#include "process_util.hpp"
#include "robosync/deploy/proc_net.hpp"

namespace robosync::testing {
namespace {

const fs::path kSource = ROBOSYNC_SOURCE_DIR;

int sh(const std::string& command) { return std::system((command + " >/dev/null 2>&1").c_str()); }

/// A UDP port for a test's discovery server: below the RTPS port range (7400 + 250 × domain), so
/// no swarm's participant takes it, and different for concurrent test runs.
int server_port() { return 7000 + ::getpid() % 400; }

using deploy::udp_port_bound;

/// A network namespace with only a loopback interface, multicast-capable and routed (so a
/// participant's multicast is really sent), whose firewall drops all IPv4 multicast and counts
/// it: "multicast filtered", as on many container networks and clouds.
class NoMulticastNamespace {
 public:
  NoMulticastNamespace() : name_("robosync-nomc-" + std::to_string(::getpid())) {
    sh("ip netns delete " + name_);
    if (sh("ip netns add " + name_) != 0) {
      why_ = "cannot create a network namespace (needs root and iproute2)";
      return;
    }
    created_ = true;
    const fs::path rules = fs::temp_directory_path() / (name_ + ".nft");
    std::ofstream(rules) << "table ip robosync_nomc {\n"
                            "  chain out { type filter hook output priority 0; ip daddr 224.0.0.0/4 counter drop; }\n"
                            "  chain in { type filter hook input priority 0; ip daddr 224.0.0.0/4 counter drop; }\n"
                            "}\n";
    const std::string in_ns = "ip netns exec " + name_ + " ";
    if (sh(in_ns + "ip link set lo up multicast on") != 0 || sh(in_ns + "ip route add 224.0.0.0/4 dev lo") != 0 ||
        sh(in_ns + "nft -f " + rules.string()) != 0) {
      why_ = "cannot configure the namespace's loopback, multicast route and nftables firewall (needs nft and nf_tables)";
    }
    fs::remove(rules);
  }
  ~NoMulticastNamespace() {
    if (created_) sh("ip netns delete " + name_);
  }
  NoMulticastNamespace(const NoMulticastNamespace&) = delete;
  NoMulticastNamespace& operator=(const NoMulticastNamespace&) = delete;

  /// Empty when usable, else why not.
  [[nodiscard]] const std::string& unusable() const { return why_; }

  /// `ip netns exec NAME exe args...`
  [[nodiscard]] std::vector<std::string> exec(const std::string& exe, std::vector<std::string> args) const {
    args.insert(args.begin(), {"netns", "exec", name_, exe});
    return args;
  }

  /// Multicast packets the firewall dropped so far (sent or received).
  [[nodiscard]] long dropped_multicast_packets() const {
    const std::string out_file = (fs::temp_directory_path() / (name_ + ".count")).string();
    (void)std::system(("ip netns exec " + name_ + " nft list ruleset > " + out_file + " 2>/dev/null").c_str());
    std::ifstream in(out_file);
    long total = 0;
    std::string word;
    while (in >> word) {
      if (word == "packets") {
        long n = 0;
        in >> n;
        total += n;
      }
    }
    fs::remove(out_file);
    return total;
  }

 private:
  std::string name_;
  std::string why_;
  bool created_ = false;
};

const char* kIp = "/usr/sbin/ip";

void expect_converged(const fs::path& out, const std::string& mode, const std::string& log) {
  const auto s = read_json(out / "summary.json");
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-3) << log;
  EXPECT_EQ(s["discovery"]["mode"], mode);
  const double all_ready = s["discovery"]["all_ready_s"].get<double>();
  EXPECT_GT(all_ready, 0.0);
  std::printf("discovery (%s): all agents ready %.3f s after launch\n", mode.c_str(), all_ready);
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    EXPECT_TRUE(s["robots"][id]["completed"].get<bool>()) << id;
    EXPECT_GT(s["discovery"]["agents"][id]["ready_s"].get<double>(), 0.0) << id;
  }
}

TEST(Discovery, LaunchStartsADiscoveryServerAndTheSwarmFindsItselfThroughIt) {
  const auto dir = fresh_dir("discovery-server");
  const int port = server_port();
  const auto file = test_swarm(dir, "ds", 111, 2.0, 0.2,
                               "discovery: {mode: server, servers: [{port: " + std::to_string(port) + "}]}");
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", (dir / "run").string(), "--no-plots"}, dir / "launch.log");
  ASSERT_EQ(launch.wait(90), 0) << launch.output();
  expect_converged(dir / "run", "server", launch.output());
  EXPECT_TRUE(fs::exists(dir / "run/discovery-server-0.log"));
  EXPECT_FALSE(udp_port_bound(port)) << "launch left its discovery server running";
}

TEST(Discovery, LaunchRefusesAPortThatIsTakenAndSaysSo) {
  const auto dir = fresh_dir("discovery-port-taken");
  const int port = server_port();
  const auto file = test_swarm(dir, "dstaken", 112, 1.0, 0.2,
                               "discovery: {mode: server, servers: [{port: " + std::to_string(port) + "}]}");
  Process blocker("/usr/bin/fast-discovery-server", {"-i", "0", "-l", "127.0.0.1", "-p", std::to_string(port)}, dir / "blocker.log");
  for (int i = 0; i < 200 && !udp_port_bound(port); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(udp_port_bound(port)) << blocker.output();
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", (dir / "run").string(), "--no-plots"}, dir / "launch.log");
  EXPECT_NE(launch.wait(30), 0);
  EXPECT_NE(launch.output().find("is taken"), std::string::npos) << launch.output();
}

/// Runs `launch FILE` inside `ns`, returns its exit status.
int launch_in(const NoMulticastNamespace& ns, const fs::path& file, const fs::path& out, const fs::path& log,
              std::string& output, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args{"launch", file.string(), "--out", out.string(), "--no-plots"};
  args.insert(args.end(), extra.begin(), extra.end());
  Process p(kIp, ns.exec(ROBOSYNC_BIN, args), log);
  const int rc = p.wait(90);
  output = p.output();
  return rc;
}

TEST(Discovery, WithMulticastDroppedServerAndPeerDiscoveryStillWork) {
  NoMulticastNamespace ns;
  if (!ns.unusable().empty()) GTEST_SKIP() << "no namespace without multicast: " << ns.unusable();
  const auto dir = fresh_dir("discovery-no-multicast");
  std::string output;

  // The control: plain multicast discovery finds nobody here, and the firewall saw it try.
  const auto mc = test_swarm(dir, "nomc-multicast", 113, 1.0, 0.2);
  {
    std::string text = slurp(mc);
    text.replace(text.find("ready_timeout: 30"), 17, "ready_timeout: 4");
    std::ofstream(mc) << text;
  }
  EXPECT_NE(launch_in(ns, mc, dir / "multicast", dir / "multicast.log", output), 0) << output;
  EXPECT_NE(output.find("not ready"), std::string::npos) << output;
  EXPECT_GT(ns.dropped_multicast_packets(), 0) << "Fast DDS sent no multicast: the control proves nothing";

  // A discovery server (started by launch inside the namespace).
  const auto ds = test_swarm(dir, "nomc-server", 114, 2.0, 0.2,
                             "discovery: {mode: server, servers: [{port: " + std::to_string(server_port()) + "}]}");
  ASSERT_EQ(launch_in(ns, ds, dir / "server", dir / "server.log", output), 0) << output;
  expect_converged(dir / "server", "server", output);

  // Unicast peers, Fast DDS and Cyclone DDS agents in one swarm.
  const auto peers = test_swarm(dir, "nomc-peers", 115, 2.0, 0.2, "discovery: {mode: peers, peers: [127.0.0.1]}");
  {
    std::string text = slurp(peers);
    text.replace(text.find("  - id: arm2"), 12, "  - middleware: cyclonedds\n    id: arm2");
    std::ofstream(peers) << text;
  }
  ASSERT_EQ(launch_in(ns, peers, dir / "peers", dir / "peers.log", output), 0) << output;
  expect_converged(dir / "peers", "peers", output);
  EXPECT_EQ(read_json(dir / "peers/arm2.json")["middleware"], "cyclonedds");
  EXPECT_EQ(read_json(dir / "peers/arm1.json")["middleware"], "fastdds");

  // Cyclone alone, in its default (unicast on loopback) configuration.
  const auto cyclone = test_swarm(dir, "nomc-cyclone", 116, 2.0, 0.2);
  ASSERT_EQ(launch_in(ns, cyclone, dir / "cyclone", dir / "cyclone.log", output, {"--middleware", "cyclonedds"}), 0) << output;
  expect_converged(dir / "cyclone", "multicast", output);
}

/// Starts one agent of `file` with `env` in its environment and returns its log once it has run
/// `seconds` (it waits for a coordinator that never comes, then is killed).
std::string agent_output_with_env(const fs::path& file, const fs::path& dir, const std::string& env,
                                  const std::vector<std::string>& extra, double seconds, const std::function<void()>& probe) {
  std::vector<std::string> args{env, ROBOSYNC_AGENT_BIN, "--swarm", file.string(), "--robot", "arm1", "--out", dir.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  Process agent("/usr/bin/env", args, dir / "agent.log");
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  probe();
  return agent.output();
}

TEST(Discovery, AFastDdsXmlProfileInTheEnvironmentTakesEffect) {
  // The profile gives the participant a fixed id (robosync sets none), which fixes the UDP port
  // it listens on for discovery: 7400 + 250 × domain + 10 + 2 × id.
  const auto dir = fresh_dir("fastdds-profile");
  const int domain = 117, id = 57;
  const auto profile = dir / "profile.xml";
  std::ofstream(profile) << R"(<?xml version="1.0" encoding="UTF-8"?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="robosync_test" is_default_profile="true">
    <rtps><participantID>)" << id << R"(</participantID></rtps>
  </participant>
</profiles>
)";
  const auto file = test_swarm(dir, "profile", domain, 1.0);
  const int port = 7400 + 250 * domain + 10 + 2 * id;
  ASSERT_FALSE(udp_port_bound(port));
  bool bound = false;
  const auto log = agent_output_with_env(file, dir, "FASTRTPS_DEFAULT_PROFILES_FILE=" + profile.string(), {}, 1.5,
                                         [&] { bound = udp_port_bound(port); });
  EXPECT_TRUE(bound) << "no socket on port " << port << ": the profile's participantID was ignored\n" << log;
}

TEST(Discovery, CycloneddsUriInTheEnvironmentTakesEffect) {
  // The configuration turns on Cyclone's trace, which writes the configuration it runs with.
  const auto dir = fresh_dir("cyclonedds-uri");
  const auto trace = dir / "cyclone-trace.log";
  const std::string uri = "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
                          "<AllowMulticast>false</AllowMulticast></General><Tracing><Verbosity>config</Verbosity>"
                          "<OutputFile>" + trace.string() + "</OutputFile></Tracing></Domain></CycloneDDS>";
  const auto file = test_swarm(dir, "uri", 118, 1.0);
  const auto log = agent_output_with_env(file, dir, "CYCLONEDDS_URI=" + uri, {"--middleware", "cyclonedds"}, 1.5, [] {});
  ASSERT_TRUE(fs::exists(trace)) << "Cyclone wrote no trace: CYCLONEDDS_URI was ignored\n" << log;
  EXPECT_NE(slurp(trace).find("Tracing/OutputFile"), std::string::npos) << slurp(trace).substr(0, 2000);
}

}  // namespace
}  // namespace robosync::testing
