// Swarms in docker containers, every process its own host on a bridge network (robosync compose):
// they converge; a `docker kill`ed agent is dropped and rejoins after `docker start`; an agent cut
// off by `docker network disconnect` falls back to q_d alone and rejoins when reconnected.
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

double seconds_into_run(const nlohmann::json& report, std::int64_t monotonic) {
  return static_cast<double>(monotonic - report["start_time_ns"].get<std::int64_t>()) * 1e-9;
}

/// The first `event` ("left" / "joined") of `peer` in an agent's report after run time `after`; -1 if none.
double peer_event(const nlohmann::json& report, const std::string& peer, const std::string& event, double after) {
  for (const auto& e : report["peer_events"]) {
    if (e["peer"] == peer && e["event"] == event && e["t"].get<double>() > after) return e["t"].get<double>();
  }
  return -1.0;
}

/// robosync summarize on a run folder: its summary.json.
nlohmann::json summarize(const fs::path& run) {
  const auto r = run_command(std::string(ROBOSYNC_BIN) + " summarize " + run.string() + " --no-plots");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return r.exit_code == 0 ? read_json(run / "summary.json") : nlohmann::json::object();
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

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
  ComposeSwarm swarm(docker_swarm(dir, "kill", 161, 14.0), dir, "kill", 161);
  ASSERT_TRUE(swarm.up());
  ASSERT_TRUE(swarm.wait_for_log("coordinator", "starts in", 90)) << swarm.logs("coordinator");
  sleep_s(3.0);

  ASSERT_EQ(run_command("docker kill " + swarm.container("arm2")).exit_code, 0);
  const std::int64_t killed_at = monotonic_ns();
  sleep_s(2.0);
  const std::int64_t restart_at = monotonic_ns();
  ASSERT_EQ(run_command("docker start " + swarm.container("arm2")).exit_code, 0);
  const double start_s = static_cast<double>(monotonic_ns() - restart_at) * 1e-9;

  const auto codes = swarm.wait_all(kServices, 90);
  swarm.save_logs(kServices);
  ASSERT_EQ(codes, (std::vector<int>{0, 0, 0, 0})) << swarm.logs("coordinator") << swarm.logs("arm2");

  const auto run = swarm.run();
  const auto arm1 = read_json(run / "arm1.json");
  const auto arm3 = read_json(run / "arm3.json");
  const double kill_t = seconds_into_run(arm1, killed_at);
  const double restart_t = seconds_into_run(arm1, restart_at);
  for (const auto* r : {&arm1, &arm3}) {
    const double left = peer_event(*r, "arm2", "left", 1.0);
    const double joined = peer_event(*r, "arm2", "joined", left);
    ASSERT_GT(left, 0) << r->dump(2);
    // The agent's staleness check (50 ms) or the writer's lease drops it; docker kill itself takes time.
    EXPECT_LT(left - kill_t, kLease + 0.5) << "detected " << left - kill_t << " s after docker kill";
    EXPECT_GT(joined, restart_t) << "rejoined after docker start";
    EXPECT_TRUE((*r)["completed"].get<bool>());
    std::printf("%s: arm2 dropped %.3f s after docker kill, rejoined %.3f s after docker start (which took %.2f s)\n",
                (*r)["robot"].get<std::string>().c_str(), left - kill_t, joined - restart_t, start_s);
  }
  EXPECT_GE(arm1["peers_restarted"].get<int>(), 1);
  const auto arm2 = read_json(run / "arm2.json");
  EXPECT_GT(arm2["first_step"].get<long>(), 0) << "the restarted container joined the run under way";
  EXPECT_TRUE(arm2["completed"].get<bool>());
  EXPECT_NE(slurp(run / "coordinator.log").find("agent arm2 lost"), std::string::npos);

  // The swarm converges again with the restarted agent.
  const auto s = summarize(run);
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-3);
  EXPECT_LT(max_q_difference(run / "arm1.csv", run / "arm2.csv", 2, 12.0, 14.1), 1e-3);
}

TEST_F(Docker, AnAgentCutOffByANetworkPartitionTracksQdAloneAndRejoinsWhenReconnected) {
  const auto dir = fresh_dir("docker-partition");
  ComposeSwarm swarm(docker_swarm(dir, "partition", 162, 16.0), dir, "partition", 162);
  ASSERT_TRUE(swarm.up());
  ASSERT_TRUE(swarm.wait_for_log("coordinator", "starts in", 90)) << swarm.logs("coordinator");
  sleep_s(3.0);

  ASSERT_EQ(run_command("docker network disconnect " + swarm.network() + " " + swarm.container("arm2")).exit_code, 0);
  const std::int64_t cut_at = monotonic_ns();
  sleep_s(4.0);
  const std::int64_t heal_at = monotonic_ns();
  const auto reconnect =
      run_command("docker network connect --ip " + swarm.address(2) + " " + swarm.network() + " " + swarm.container("arm2"));
  ASSERT_EQ(reconnect.exit_code, 0) << reconnect.output;

  const auto codes = swarm.wait_all(kServices, 90);
  swarm.save_logs(kServices);
  ASSERT_EQ(codes, (std::vector<int>{0, 0, 0, 0})) << swarm.logs("coordinator") << swarm.logs("arm2");

  const auto run = swarm.run();
  const auto arm1 = read_json(run / "arm1.json");
  const auto arm2 = read_json(run / "arm2.json");
  const double cut_t = seconds_into_run(arm1, cut_at);
  const double heal_t = seconds_into_run(arm1, heal_at);
  // Both sides see the other leave, and come back after the reconnect.
  for (const auto& [report, peer] : {std::pair{&arm1, "arm2"}, std::pair{&arm2, "arm1"}, std::pair{&arm2, "arm3"}}) {
    const double left = peer_event(*report, peer, "left", 1.0);
    const double joined = peer_event(*report, peer, "joined", left);
    EXPECT_GT(left, cut_t - 0.1) << (*report)["robot"] << " <- " << peer;
    EXPECT_LT(left, cut_t + kLease + 0.5) << (*report)["robot"] << " <- " << peer;
    EXPECT_GT(joined, heal_t) << (*report)["robot"] << " <- " << peer;
    std::printf("%s: %s left %.3f s after the cut, rejoined %.3f s after the reconnect\n",
                (*report)["robot"].get<std::string>().c_str(), peer, left - cut_t, joined - heal_t);
  }
  // The isolated agent lost the coordinator and followed its own copy of the trajectory.
  EXPECT_GE(arm2["coordinator_lost"].get<int>(), 1);
  EXPECT_GT(arm2["desired_fallbacks"].get<long>(), 200 * 2) << "at least 2 of the 4 s cut off on its own q_d";
  for (const std::string id : {"arm1", "arm2", "arm3"}) {
    const auto r = read_json(run / (id + ".json"));
    EXPECT_TRUE(r["completed"].get<bool>()) << id;
    EXPECT_EQ(r["controller_faults"].get<long>(), 0) << id;
    // Safe on both sides: every arm keeps tracking q_d through the partition.
    EXPECT_LT(max_value(run / (id + ".csv"), "tracking_error", cut_t, heal_t), 1e-2) << id << " during the partition";
  }
  EXPECT_LT(max_q_difference(run / "arm1.csv", run / "arm3.csv", 2, cut_t, heal_t), 1e-3) << "the connected side stays synchronized";

  const auto s = summarize(run);
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-3);
}

}  // namespace
}  // namespace robosync::testing
