// Swarms in docker containers, every process its own host on a bridge network (robosync compose):
// they converge; a `docker kill`ed agent is dropped and rejoins after `docker start`; an agent cut
// off by `docker network disconnect` falls back to q_d alone and rejoins when reconnected; latency and
// loss on one agent's link (tc netem where the kernel has it, else robosync's impairment layer).
// Skipped, with the reason, where no Docker Engine answers. Every test takes its containers and
// network down, also when it fails (ComposeSwarm). DDS domains 160-169, one per test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "docker_util.hpp"

namespace robosync::testing {
namespace {

const std::vector<std::string> kServices{"coordinator", "arm1", "arm2", "arm3"};
constexpr double kLease = 0.5;  // config/docker-three-arms.yaml dds.lease

class Docker : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto why = docker_unavailable();
    if (!why.empty()) GTEST_SKIP() << "docker tests skipped: " << why;
    ASSERT_EQ(run_command("docker image inspect " + kImage).exit_code, 0)
        << kImage << " is missing: the ctest fixture docker_images (docker/build-images.sh) builds it";
  }
};


/// A peer's outage as an agent saw it: `rejoined`, its first "joined" event after run time
/// `heal`; `left`, the last "left" before that (so the peer stayed out from `left` to
/// `rejoined`). A stall of the loaded host can drop a peer for a moment before the fault too: the
/// outage is the one that ends with the rejoin. -1 when there is none.
struct Outage {
  double left = -1.0;
  double rejoined = -1.0;
};
Outage outage(const nlohmann::json& report, const std::string& peer, double heal) {
  Outage o;
  for (const auto& e : report["peer_events"]) {
    if (e["peer"] != peer) continue;
    const double t = e["t"].get<double>();
    if (e["event"] == "joined" && t > heal) {
      o.rejoined = t;
      break;
    }
    if (e["event"] == "left") o.left = t;
  }
  if (o.rejoined < 0) o.left = -1.0;
  return o;
}

/// Seconds of run time at a CLOCK_MONOTONIC instant of this host (the containers share its clock).
double run_time(const nlohmann::json& report, std::int64_t monotonic) {
  return static_cast<double>(monotonic - report["start_time_ns"].get<std::int64_t>()) * 1e-9;
}

/// robosync summarize on a run folder: its summary.json.
nlohmann::json summarize(const fs::path& run) {
  const auto r = run_command(std::string(ROBOSYNC_BIN) + " summarize " + run.string() + " --no-plots");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return r.exit_code == 0 ? read_json(run / "summary.json") : nlohmann::json::object();
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

/// The median of max_j |q_j(a) - q_j(b)| over [from, to): whether two arms are synchronized over a
/// stretch of the run. The final instant alone can fall into a stall of this loaded host (the
/// held torque then pushes the arms apart for a moment: seen 1.3e-2 rad at 0.1 s before the end of
/// a run that had converged to 3e-5); a swarm that did not converge fails this all the same.
double median_q_difference(const fs::path& a, const fs::path& b, double from, double to) {
  auto d = q_differences(a, b, 2, from, to);
  if (d.empty()) return std::nan("");
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

/// Converged again: over the run's last 2 s the median sync error of arm2 and arm3 against arm1
/// below 1e-3 rad (the launch tests' bound), and no divergence anywhere (summary below 1e-2 rad).
void expect_converged_at_the_end(const fs::path& run, double duration) {
  for (const char* id : {"arm2", "arm3"}) {
    EXPECT_LT(median_q_difference(run / "arm1.csv", run / (std::string(id) + ".csv"), duration - 2.0, duration + 0.1), 1e-3)
        << "arm1 - " << id << " over the last 2 s";
  }
  const auto s = summarize(run);
  EXPECT_FALSE(s.value("diverged", true));
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-2);
}

TEST_F(Docker, AComposeSwarmConvergesWithEveryProcessInItsOwnContainer) {
  const auto dir = fresh_dir("docker-converge");
  const auto file = docker_swarm(dir, "converge", 160, 8.0);
  const std::string project = "rsdt-" + std::to_string(::getpid()) + "-converge";
  const auto run = dir / "run";
  // The user's command: robosync compose --run (up, wait, logs, down, summary).
  Process compose(ROBOSYNC_BIN, {"compose", file.string(), "--out", run.string(), "--project", project, "--subnet", "10.213.160.0/24",
                                 "--run", "--no-plots"},
                  dir / "compose.log");
  struct Down {  // --run takes the project down itself; this is for a test that fails before it does
    std::string project;
    ~Down() { run_command("docker ps -aq --filter label=com.docker.compose.project=" + project + " | xargs -r docker rm -f; docker network rm " + project + "-net 2>/dev/null"); }
  } down{project};
  // The image's health check: a running agent's container turns healthy.
  std::string health;
  for (int i = 0; i < 150 && health != "healthy" && compose.running(); ++i) {
    health = run_command("docker inspect -f '{{.State.Health.Status}}' " + project + "-arm1").output;
    health.erase(health.find_last_not_of(" \n") + 1);
    sleep_s(0.2);
  }
  ASSERT_EQ(compose.wait(150), 0) << compose.output();
  EXPECT_EQ(health, "healthy") << "arm1's container health during the run";

  const auto s = read_json(run / "summary.json");
  EXPECT_EQ(s["mode"], "compose");
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-3) << compose.output();
  EXPECT_LT(s["max_final_tracking_error"].get<double>(), 1e-2) << compose.output();
  EXPECT_EQ(s["discovery"]["mode"], "peers");
  for (const std::string id : {"arm1", "arm2", "arm3"}) {
    const auto& r = s["robots"][id];
    EXPECT_TRUE(r["completed"].get<bool>()) << id;
    EXPECT_EQ(r["container"], project + "-" + id);
    EXPECT_GT(r["samples_received"].get<long>(), 2 * 200 * 7) << id << ": two peers at 200 Hz for 8 s, over UDP between containers";
    EXPECT_GT(r["peer_age_us"]["p50"].get<double>(), 0.0) << id;
    for (const auto& f : {id + ".csv", id + ".json", id + ".log"}) EXPECT_TRUE(fs::exists(run / f)) << f;
    std::printf("%s: peer age p50 %.0f us p99 %.0f us, wake-up lateness p99 %.0f us, overruns %ld\n", id.c_str(),
                r["peer_age_us"]["p50"].get<double>(), r["peer_age_us"]["p99"].get<double>(),
                r["wakeup_lateness_us"]["p99"].get<double>(), r["overruns"].get<long>());
  }
  EXPECT_TRUE(fs::exists(run / "coordinator.log"));
  EXPECT_NE(slurp(run / "coordinator.log").find("complete"), std::string::npos);
  // Taken down: no container and no network of the project is left.
  EXPECT_EQ(run_command("docker ps -aq --filter label=com.docker.compose.project=" + project).output, "");
  EXPECT_NE(run_command("docker network inspect " + project + "-net").exit_code, 0);
}

TEST_F(Docker, AKilledAgentContainerIsDroppedAndRejoinsWhenStartedAgain) {
  const auto dir = fresh_dir("docker-kill");
  const double duration = 16.0;
  ComposeSwarm swarm(docker_swarm(dir, "kill", 161, duration), dir, "kill", 161);
  ASSERT_TRUE(swarm.run_for(3.0));

  const std::int64_t kill_begin = monotonic_ns();
  ASSERT_EQ(run_command("docker kill " + swarm.container("arm2")).exit_code, 0);
  const std::int64_t kill_end = monotonic_ns();
  sleep_s(2.0);
  const std::int64_t start_begin = monotonic_ns();
  ASSERT_EQ(run_command("docker start " + swarm.container("arm2")).exit_code, 0);
  const std::int64_t start_end = monotonic_ns();

  ASSERT_TRUE(swarm.finish(kServices));

  const auto run = swarm.run();
  for (const std::string id : {"arm1", "arm3"}) {
    const auto r = read_json(run / (id + ".json"));
    const auto o = outage(r, "arm2", run_time(r, start_begin));
    ASSERT_GT(o.rejoined, 0) << id << " never took arm2 back after docker start: " << r["peer_events"].dump();
    // Dropped once killed (its samples stop: the 50 ms staleness check, at the latest the lease),
    // not before the kill began, and kept out until the restart.
    EXPECT_GT(o.left, run_time(r, kill_begin) - 0.2) << id;
    EXPECT_LT(o.left - run_time(r, kill_end), kLease + 0.5) << id << ": detected after docker kill returned";
    EXPECT_TRUE(r["completed"].get<bool>()) << id;
    EXPECT_GE(r["peers_restarted"].get<int>(), 1) << id << ": the restarted agent is a new incarnation";
    std::printf("%s: arm2 dropped %.3f s after docker kill returned (the command took %.2f s), rejoined %.3f s after "
                "docker start returned (the command took %.2f s)\n",
                id.c_str(), o.left - run_time(r, kill_end), static_cast<double>(kill_end - kill_begin) * 1e-9,
                o.rejoined - run_time(r, start_end), static_cast<double>(start_end - start_begin) * 1e-9);
  }
  const auto arm2 = read_json(run / "arm2.json");
  EXPECT_GT(arm2["first_step"].get<long>(), 0) << "the restarted container joined the run under way";
  EXPECT_TRUE(arm2["completed"].get<bool>());
  EXPECT_NE(slurp(run / "coordinator.log").find("agent arm2 lost"), std::string::npos);

  // The swarm converges again with the restarted agent, which came back from its initial state
  // (about 1 rad away from the others).
  expect_converged_at_the_end(run, duration);
}

TEST_F(Docker, AnAgentCutOffByANetworkPartitionTracksQdAloneAndRejoinsWhenReconnected) {
  const auto dir = fresh_dir("docker-partition");
  const double duration = 16.0;
  ComposeSwarm swarm(docker_swarm(dir, "partition", 162, duration), dir, "partition", 162);
  ASSERT_TRUE(swarm.run_for(3.0));

  const std::int64_t cut_begin = monotonic_ns();
  ASSERT_EQ(run_command("docker network disconnect " + swarm.network() + " " + swarm.container("arm2")).exit_code, 0);
  const std::int64_t cut_end = monotonic_ns();
  sleep_s(4.0);
  const std::int64_t heal_begin = monotonic_ns();
  const auto reconnect =
      run_command("docker network connect --ip " + swarm.address(2) + " " + swarm.network() + " " + swarm.container("arm2"));
  ASSERT_EQ(reconnect.exit_code, 0) << reconnect.output;
  const std::int64_t heal_end = monotonic_ns();

  ASSERT_TRUE(swarm.finish(kServices));

  const auto run = swarm.run();
  // Both sides see the other leave, stay apart for the partition, and meet again after it.
  for (const auto& [id, peer] : {std::pair{"arm1", "arm2"}, std::pair{"arm3", "arm2"}, std::pair{"arm2", "arm1"}, std::pair{"arm2", "arm3"}}) {
    const auto r = read_json(run / (std::string(id) + ".json"));
    const auto o = outage(r, peer, run_time(r, heal_begin));
    ASSERT_GT(o.rejoined, 0) << id << " never met " << peer << " again after the reconnect: " << r["peer_events"].dump();
    EXPECT_GT(o.left, run_time(r, cut_begin) - 0.2) << id << " <- " << peer;
    EXPECT_LT(o.left - run_time(r, cut_end), kLease + 0.5) << id << " <- " << peer;
    std::printf("%s: %s left %.3f s after the disconnect returned, back %.3f s after the reconnect returned\n", id, peer,
                o.left - run_time(r, cut_end), o.rejoined - run_time(r, heal_end));
  }
  const auto arm2 = read_json(run / "arm2.json");
  const double cut_t = run_time(arm2, cut_end);
  const double heal_t = run_time(arm2, heal_begin);
  // The isolated agent lost the coordinator and followed its own copy of the trajectory.
  EXPECT_GE(arm2["coordinator_lost"].get<int>(), 1);
  EXPECT_GT(arm2["desired_fallbacks"].get<long>(), 200 * 2) << "at least 2 of the 4 s cut off on its own q_d";
  EXPECT_NE(slurp(run / "arm2.log").find("following the trajectory it gave"), std::string::npos);
  for (const std::string id : {"arm1", "arm2", "arm3"}) {
    const auto r = read_json(run / (id + ".json"));
    EXPECT_TRUE(r["completed"].get<bool>()) << id;
    EXPECT_EQ(r["controller_faults"].get<long>(), 0) << id;
    // Safe on both sides: every arm keeps tracking q_d through the partition (errors against the
    // true q_d, two orders of magnitude below the swarm's initial spread of about 1 rad).
    EXPECT_LT(max_value(run / (id + ".csv"), "tracking_error", cut_t, heal_t), 1e-2) << id << " during the partition";
  }
  EXPECT_LT(max_q_difference(run / "arm1.csv", run / "arm3.csv", 2, cut_t, heal_t), 1e-2)
      << "the connected side stays synchronized";
  expect_converged_at_the_end(run, duration);
}

/// Why `tc qdisc ... netem` cannot impair a link here, or empty when it can: tried on the loopback
/// of a network namespace of the test's own.
std::string netem_unavailable() {
  if (run_command("command -v tc && command -v ip").exit_code != 0) return "tc or ip (iproute2) is not installed";
  const std::string ns = "rsdt-netem-" + std::to_string(::getpid());
  const auto add = run_command("ip netns add " + ns);
  if (add.exit_code != 0) return "cannot make a network namespace to try it in: " + add.output;
  const auto r = run_command("ip netns exec " + ns + " tc qdisc add dev lo root netem delay 1ms");
  run_command("ip netns del " + ns);
  if (r.exit_code == 0) return "";
  std::string why = r.output;
  why.erase(why.find_last_not_of(" \n") + 1);
  return "the kernel has no sch_netem (tc qdisc add ... netem: " + why + ")";
}

/// The host side of a container's eth0 (its veth peer), where netem delays what the container receives.
std::string host_veth(const std::string& container) {
  auto index = run_command("docker exec " + container + " cat /sys/class/net/eth0/iflink").output;
  index.erase(index.find_last_not_of(" \n") + 1);
  auto name = run_command("ip -o link | awk -F': ' '$1 == " + index + " {print $2}'").output;
  name = name.substr(0, name.find_first_of("@\n"));
  return name;
}

TEST_F(Docker, LatencyAndLossOnOneAgentsLinkShowInItsPeerAgesAndTheSwarmStaysStable) {
  const auto dir = fresh_dir("docker-impaired");
  const double delay = 0.015, jitter = 0.005, loss = 0.1;  // on what arm2 receives from its peers
  const std::string why_no_netem = netem_unavailable();
  const bool netem = why_no_netem.empty();
  const double duration = 10.0;
  fs::path file = docker_swarm(dir, "impaired", 163, duration);
  if (netem) {
    std::printf("impairment: tc netem on arm2's veth (%.0f ms + %.0f ms jitter, %.0f %% loss)\n", delay * 1e3, jitter * 1e3, loss * 100);
  } else {
    std::printf("impairment: %s: robosync's impairment layer (network.apply_to_dds) on arm2's inbound links instead\n",
                why_no_netem.c_str());
    RecordProperty("netem", why_no_netem);
    const std::string link = ", delay: " + std::to_string(delay) + ", jitter: " + std::to_string(jitter) + ", loss: " + std::to_string(loss) + "}";
    std::ofstream(file, std::ios::app) << "network:\n  apply_to_dds: true\n  links:\n    - {from: arm1, to: arm2" << link
                                       << "\n    - {from: arm3, to: arm2" << link << "\n";
  }
  ComposeSwarm swarm(file, dir, "impaired", 163);
  ASSERT_TRUE(swarm.up());
  if (netem) {
    const auto veth = host_veth(swarm.container("arm2"));
    const auto tc = run_command("tc qdisc add dev " + veth + " root netem delay " + std::to_string(delay * 1e3) + "ms " +
                                std::to_string(jitter * 1e3) + "ms loss " + std::to_string(loss * 100) + "%");
    ASSERT_EQ(tc.exit_code, 0) << veth << ": " << tc.output;
  }
  ASSERT_TRUE(swarm.finish(kServices));

  const auto run = swarm.run();
  const auto s = summarize(run);
  const auto& arm2 = s["robots"]["arm2"];
  const auto& arm1 = s["robots"]["arm1"];
  // What arm2 receives is at least `delay` old (the layer counts the delay from the instant a
  // sample is first seen; netem from when it leaves the bridge); an untouched link is younger.
  for (const char* peer : {"arm1", "arm3"}) {
    const auto& age = arm2["peer_age_us_by_peer"][peer];
    EXPECT_GE(age["p50"].get<double>(), delay * 1e6) << "arm2 <- " << peer;
    std::printf("arm2 <- %s: peer age p50 %.1f ms, p99 %.1f ms (impaired)\n", peer, age["p50"].get<double>() / 1e3,
                age["p99"].get<double>() / 1e3);
  }
  for (const char* peer : {"arm2", "arm3"}) {
    const auto& age = arm1["peer_age_us_by_peer"][peer];
    EXPECT_LT(age["p50"].get<double>(), delay * 1e6) << "arm1 <- " << peer << " is not impaired";
    std::printf("arm1 <- %s: peer age p50 %.1f ms, p99 %.1f ms\n", peer, age["p50"].get<double>() / 1e3, age["p99"].get<double>() / 1e3);
  }
  if (!netem) {
    // The layer drew the loss on the samples arm2's reader saw: 10 % of some 1800 per link.
    for (const char* peer : {"arm1", "arm3"}) {
      const auto& l = arm2["impairment"]["links"][peer];
      const double lost = l["lost"].get<double>() / l["seen"].get<double>();
      EXPECT_NEAR(lost, loss, 0.04) << "arm2 <- " << peer << ": " << l.dump();
    }
  }
  EXPECT_GT(arm2["samples_lost"].get<long>(), 0);
  // Stable: every agent completed, and the swarm converged as in the launch tests.
  for (const std::string id : {"arm1", "arm2", "arm3"}) EXPECT_TRUE(s["robots"][id]["completed"].get<bool>()) << id;
  expect_converged_at_the_end(run, duration);
}

}  // namespace
}  // namespace robosync::testing
