// `robosync latency`, `robosync scale`, `robosync sweep` and `robosync report` on tiny configurations: each runs
// real processes and writes well-formed files. No timing is asserted (docs/latency.md): only that
// every figure is there, finite and positive.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include "process_util.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using robosync::testing::fresh_dir;
using robosync::testing::read_json;
using robosync::testing::slurp;

using Outcome = robosync::testing::CommandResult;

Outcome robosync(const std::string& args) { return robosync::testing::run_command(std::string(ROBOSYNC_BIN) + " " + args); }

bool positive(const json& v) { return v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() > 0.0; }

bool gnuplot() { return std::system("gnuplot -e 'set terminal pngcairo' >/dev/null 2>&1") == 0; }

void expect_report(const fs::path& dir, const std::vector<std::string>& must_mention) {
  const Outcome r = robosync("report " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string html = slurp(dir / "report.html");
  const std::string md = slurp(dir / "report.md");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0U);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  EXPECT_EQ(html.find("src=\"" + dir.string()), std::string::npos) << "figures must be embedded, not linked";
  if (gnuplot()) {
    EXPECT_NE(html.find("src=\"data:image/png;base64,"), std::string::npos);
  }
  for (const auto& word : must_mention) {
    EXPECT_NE(html.find(word), std::string::npos) << word;
    EXPECT_NE(md.find(word), std::string::npos) << word;
  }
}

TEST(LatencyCommand, MeasuresEveryPathAndWritesFiniteRatios) {
  const fs::path dir = fresh_dir("latency");
  const Outcome r = robosync("latency --out " + dir.string() + " --samples 40 --warmup 5 --joints 2,6 --rates 1000,0 --domain 81");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json s = read_json(dir / "summary.json");
  for (const char* key : {"robosync_vs_fastdds", "robosync_vs_udp", "robosync_cyclonedds_vs_cyclonedds", "mixed_vs_robosync_fastdds",
                          "robosync_vs_fastdds_plain", "robosync_cyclonedds_vs_cyclonedds_plain", "fastdds_state_qos_vs_plain"}) {
    ASSERT_TRUE(s.contains(key)) << key;
    EXPECT_TRUE(positive(s[key]["p50"])) << key << " " << s[key].dump();
    EXPECT_TRUE(positive(s[key]["p99"])) << key << " " << s[key].dump();
  }
  EXPECT_EQ(s["paths"].size(), 11U);
  EXPECT_TRUE(s["paths_failed"].empty());
  ASSERT_EQ(s["cases"].size(), 11U * 2 * 2);
  for (const auto& c : s["cases"]) {
    EXPECT_GT(c["round_trips"].get<int>(), 0) << c.dump();
    for (const char* k : {"min", "p50", "p99", "p99_9", "max"}) EXPECT_TRUE(positive(c["rtt_us"][k])) << c.dump();
    EXPECT_LE(c["rtt_us"]["min"].get<double>(), c["rtt_us"]["max"].get<double>());
    EXPECT_TRUE(positive(c["oneway_us"]["p50"])) << c.dump();
  }
  EXPECT_GT(robosync::testing::data_rows(dir / "latency.csv"), 0U);
  if (gnuplot()) {
    for (const char* png : {"cdf_fastdds.png", "cdf_cyclonedds.png", "hist_fastdds.png", "rtt_vs_joints.png"}) {
      EXPECT_GT(fs::file_size(dir / png), 1000U) << png;
    }
  }
  expect_report(dir, {"robosync_vs_fastdds", "robosync-cyclonedds"});
}

TEST(ScaleCommand, RunsATwoAgentSwarmAndReportsEveryFigure) {
  const fs::path dir = fresh_dir("scale");
  const Outcome r = robosync("scale --out " + dir.string() + " --n 2 --rates 1000 --duration 1 --domain 82");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json s = read_json(dir / "summary.json");
  ASSERT_EQ(s["points"].size(), 1U);
  const json& p = s["points"][0];
  EXPECT_TRUE(p["ok"].get<bool>()) << p.dump();
  EXPECT_TRUE(positive(p["discovery_ms"])) << p.dump();
  EXPECT_TRUE(positive(p["steps"])) << p.dump();
  EXPECT_TRUE(positive(p["peer_age_us"]["p50"])) << p.dump();
  EXPECT_TRUE(positive(p["peer_age_us"]["p99"])) << p.dump();
  EXPECT_TRUE(positive(p["cpu_pct_per_agent"]["median"])) << p.dump();
  EXPECT_TRUE(p["overrun_pct"].is_number());
  EXPECT_TRUE(p["lost_pct"].is_number());
  EXPECT_TRUE(s["largest_n_under_1pct_overruns"].contains("1000"));
  if (gnuplot()) {
    EXPECT_GT(fs::file_size(dir / "scale.png"), 1000U);
  }
  expect_report(dir, {"Per swarm size"});
  // The swarm's own folder is a `launch` run: its report has the per-robot tables.
  expect_report(dir / "n2_1000hz", {"a00", "a01", "peer age p99"});
}

TEST(ScaleCommand, RunsVariantsSideBySideWithTheMachineFloor) {
  const fs::path dir = fresh_dir("scale-variants");
  // +fifo needs CAP_SYS_NICE: without it the run still completes and says what was refused.
  const Outcome r = robosync("scale --out " + dir.string() + " --n 2 --rates 100 --duration 0.5 --domain 82" +
                             " --variants fastdds,cyclonedds+fifo=20 --repeats 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json s = read_json(dir / "summary.json");
  ASSERT_EQ(s["points"].size(), 4U);
  // Interleaved: both variants of repeat 0, then both of repeat 1.
  EXPECT_EQ(s["points"][0]["variant"], "fastdds");
  EXPECT_EQ(s["points"][1]["variant"], "cyclonedds+fifo=20");
  EXPECT_EQ(s["points"][1]["middleware"], "cyclonedds");
  EXPECT_EQ(s["points"][1]["fifo_priority"], 20);
  EXPECT_EQ(s["points"][2]["repeat"], 1);
  ASSERT_EQ(s["medians"].size(), 2U);
  for (const auto& m : s["medians"]) {
    EXPECT_EQ(m["repeats"], 2) << m.dump();
    EXPECT_EQ(m["overrun_pct_each"].size(), 2U) << m.dump();
    EXPECT_TRUE(m["overrun_pct"].is_number()) << m.dump();
  }
  for (const auto& p : s["points"]) {
    EXPECT_TRUE(p["ok"].get<bool>()) << p.dump();
    EXPECT_TRUE(positive(p["steps"])) << p.dump();
    EXPECT_TRUE(fs::exists(dir / p["dir"].get<std::string>() / "swarm.yaml")) << p.dump();
  }
  EXPECT_NE(slurp(dir / "n2_100hz_cyclonedds-fifo-20_r1" / "swarm.yaml").find("fifo_priority: 20"), std::string::npos);
  const json& by = s["largest_n_under_1pct_overruns_by_variant"];
  EXPECT_TRUE(by.contains("fastdds") && by["fastdds"].contains("100")) << by.dump();
  EXPECT_TRUE(by.contains("cyclonedds+fifo=20")) << by.dump();
  EXPECT_EQ(s["largest_n_under_1pct_overruns"], by["fastdds"]) << "the first variant is the baseline";
  // The floor: one lone sleeping thread per scheduling policy in use.
  for (const char* policy : {"other", "fifo=20"}) {
    const json& f = s["scheduling_floor"]["100"][policy];
    EXPECT_TRUE(positive(f["steps"])) << policy << ": " << s["scheduling_floor"].dump();
    EXPECT_TRUE(positive(f["wakeup_lateness_us"]["p50"])) << policy;
  }
  const std::string csv = slurp(dir / "scale.csv");
  EXPECT_NE(csv.find(",variant,fifo_priority,topology,state_layout,wakeups_per_step,desired_hz,coordinator_cpu_pct,state_hz,"
                     "max_final_sync_error\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",cyclonedds+fifo=20,20,all-to-all,per_robot,"), std::string::npos) << csv;
  expect_report(dir, {"Medians over repeats", "Machine floor", "cyclonedds+fifo=20"});
}

TEST(ScaleCommand, RingsAndStarsCostTheirEdgesWithPerRobotPartitions) {
  // A ring of 5 and a star of 4 in both state layouts: with per-robot partitions no agent receives
  // a sample of a robot it is not coupled to; with the shared one the ring's agents receive every
  // robot's (each drops the two strangers'). Each agent reports its threads' wake-ups per step.
  for (const char* topology : {"ring", "star"}) {
    const fs::path dir = fresh_dir(std::string("scale-") + topology);
    const int n = std::string(topology) == "ring" ? 5 : 4;
    const Outcome r = robosync("scale --out " + dir.string() + " --n " + std::to_string(n) + " --rates 100 --duration 1 --domain 82" +
                               " --no-plots --topology " + topology + " --variants fastdds,cyclonedds+shared");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const json s = read_json(dir / "summary.json");
    EXPECT_EQ(s["topology"], topology);
    ASSERT_EQ(s["points"].size(), 2U);
    for (const auto& p : s["points"]) {
      ASSERT_TRUE(p["ok"].get<bool>()) << p.dump();
      EXPECT_EQ(p["topology"], topology);
      EXPECT_TRUE(positive(p["per_step"]["wakeups"])) << p.dump();
      EXPECT_TRUE(positive(p["per_step"]["control_wakeups"])) << p.dump();
      if (p["state_layout"] == "per_robot") {
        EXPECT_EQ(p["samples_not_coupled"].get<double>(), 0.0) << p.dump();
      } else {
        EXPECT_GT(p["samples_not_coupled"].get<double>(), 0.0) << p.dump();
      }
    }
    const std::string yaml = slurp(dir / (std::string("n") + std::to_string(n) + "_100hz_fastdds") / "swarm.yaml");
    EXPECT_NE(yaml.find(std::string("topology: ") + topology), std::string::npos) << yaml;
    const json agent = read_json(dir / (std::string("n") + std::to_string(n) + "_100hz_fastdds") / "a01.json");
    ASSERT_TRUE(agent.contains("context_switches")) << agent.dump(2);
    bool control = false;
    for (const auto& t : agent["context_switches"]["threads"]) control = control || t["control"].get<bool>();
    EXPECT_TRUE(control) << "the control thread is marked";
  }
}

TEST(ScaleCommand, ASlowerDesiredStreamIsExtrapolatedBetweenSamples) {
  // +desired=10 at 100 Hz: the coordinator sends q_d every 10th step (runtime.desired_period 0.1)
  // and the agents' desired_timeout outlasts that period by default, so no agent falls back to
  // its own copy between two samples (with the 10 ms timeout of an every-step stream, 9 of 10
  // steps would).
  const fs::path dir = fresh_dir("scale-desired");
  const Outcome r = robosync("scale --out " + dir.string() + " --n 2 --rates 100 --duration 1 --domain 82 --no-plots" +
                             " --variants cyclonedds+desired=10");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json s = read_json(dir / "summary.json");
  ASSERT_EQ(s["points"].size(), 1U);
  ASSERT_TRUE(s["points"][0]["ok"].get<bool>()) << s["points"][0].dump();
  EXPECT_EQ(s["points"][0]["desired_hz"].get<double>(), 10.0);
  EXPECT_NE(slurp(dir / "n2_100hz" / "swarm.yaml").find("desired_period: 0.1"), std::string::npos);
  for (const char* id : {"a00", "a01"}) {
    const json a = read_json(dir / "n2_100hz" / (std::string(id) + ".json"));
    EXPECT_LE(a["desired_fallbacks"].get<int>(), 2) << id << ": " << a.dump();
    EXPECT_EQ(a["desired_missing"].get<int>(), 0) << id;
  }
}

TEST(ScaleCommand, ASlowerStateStreamIsPredictedBetweenSamples) {
  // +state=50 at 100 Hz: each agent of a ring of 3 publishes its state every other step
  // (runtime.state_period 0.02); its peers receive half the samples and carry the newest by
  // their peer prediction, so none goes stale or leaves the coupling, and the swarm synchronizes.
  const fs::path dir = fresh_dir("scale-state");
  const Outcome r = robosync("scale --out " + dir.string() + " --n 3 --rates 100 --duration 1.5 --domain 82 --no-plots" +
                             " --topology ring --variants cyclonedds,cyclonedds+state=50");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json s = read_json(dir / "summary.json");
  ASSERT_EQ(s["points"].size(), 2U);
  const json& every = s["points"][0];
  const json& half = s["points"][1];
  ASSERT_TRUE(every["ok"].get<bool>()) << every.dump();
  ASSERT_TRUE(half["ok"].get<bool>()) << half.dump();
  EXPECT_EQ(every["state_hz"].get<double>(), 100.0);
  EXPECT_EQ(half["state_hz"].get<double>(), 50.0);
  EXPECT_NE(slurp(dir / "n3_100hz_cyclonedds-state-50" / "swarm.yaml").find("state_period: 0.02"), std::string::npos);
  EXPECT_EQ(half["samples_lost"].get<double>(), 0.0) << "sequence numbers count published samples: " << half.dump();
  // What the control steps took in (the pre-run announcements left out): a new sample from each
  // of its two peers every other step. Not a ratio to the every-step run: a late step there takes
  // only the newest of the samples that arrived meanwhile (seen: 691 of 900 on a host stealing a
  // third of the CPU, when the half-rate run took 445 of 450).
  double accepted_every = 0, accepted_half = 0, due_half = 0;
  for (const char* id : {"a00", "a01", "a02"}) {
    const json e = read_json(dir / "n3_100hz_cyclonedds" / (std::string(id) + ".json"));
    const json a = read_json(dir / "n3_100hz_cyclonedds-state-50" / (std::string(id) + ".json"));
    accepted_every += e["samples_accepted"].get<double>();
    accepted_half += a["samples_accepted"].get<double>();
    due_half += 2.0 * std::ceil(a["steps"].get<double>() / 2.0);
    EXPECT_EQ(a["stale_peer_steps"].get<int>(), 0) << id << ": " << a.dump();
    EXPECT_EQ(a["peers_lost"].get<int>(), 0) << id;
  }
  EXPECT_NEAR(accepted_half, due_half, 0.1 * due_half) << "of the samples published every other step";
  EXPECT_GT(accepted_every, 1.2 * accepted_half) << "the every-step run took in more";
  EXPECT_LT(half["max_final_sync_error"].get<double>(), 10 * every["max_final_sync_error"].get<double>() + 1e-4) << half.dump();
}

TEST(ScaleCommand, TheUdpFloorSendsTheSwarmsTrafficWithoutDds) {
  // udp: the same ring's datagrams between plain processes (no DDS, no robosync agent), beside a
  // real swarm in the same run. Each of the 3 agents hears its 2 ring peers every step and the
  // coordinator every step (udp) or every 10th (+desired=10): 51 steps (k = 0 .. 50, as the
  // agents run them), 3 x 51 x 3 samples against 3 x (51 x 2 + 6).
  const fs::path dir = fresh_dir("scale-udp-floor");
  const Outcome r = robosync("scale --out " + dir.string() + " --n 3 --rates 100 --duration 0.5 --domain 82 --no-plots" +
                             " --topology ring --variants udp,udp+thread+desired=10,fastdds,udp+state=50");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json s = read_json(dir / "summary.json");
  ASSERT_EQ(s["points"].size(), 4U);
  std::map<std::string, json> by;
  for (const auto& p : s["points"]) by[p["variant"].get<std::string>()] = p;
  for (const char* v : {"udp", "udp+thread+desired=10", "fastdds"}) {
    const json& p = by[v];
    ASSERT_TRUE(p["ok"].get<bool>()) << p.dump();
    if (p["middleware"] == "udp") {
      EXPECT_EQ(p["steps"].get<double>(), 153.0) << v;
    }
    EXPECT_TRUE(p["overrun_pct"].is_number()) << p.dump();
    EXPECT_TRUE(positive(p["cpu_pct_per_agent"]["median"])) << p.dump();
    EXPECT_TRUE(positive(p["coordinator_cpu_pct"])) << p.dump();
    EXPECT_TRUE(positive(p["per_step"]["wakeups"])) << p.dump();
    EXPECT_TRUE(positive(p["peer_age_us"]["p50"])) << p.dump();
  }
  EXPECT_EQ(by["udp"]["middleware"], "udp");
  EXPECT_EQ(by["udp"]["state_layout"], "none");
  EXPECT_EQ(by["udp+thread+desired=10"]["desired_hz"].get<double>(), 10.0);
  const double every = by["udp"]["samples_received"].get<double>();
  const double slow = by["udp+thread+desired=10"]["samples_received"].get<double>();
  EXPECT_NEAR(every, 459.0, 46.0) << by["udp"].dump();
  EXPECT_NEAR(slow, 324.0, 33.0) << by["udp+thread+desired=10"].dump();
  // +state=50: the peers' datagrams on every other step (26 of 51), the coordinator's on every one.
  EXPECT_NEAR(by["udp+state=50"]["samples_received"].get<double>(), 309.0, 31.0) << by["udp+state=50"].dump();
  EXPECT_EQ(by["udp+state=50"]["state_hz"].get<double>(), 50.0);
  EXPECT_NE(slurp(dir / "n3_100hz_udp" / "swarm.yaml").find("no DDS"), std::string::npos);
}

TEST(ScaleCommand, ItsSwarmsAreControlLoopsThatHoldTheirRate) {
  // The generated gains once diverged at 100 Hz (kd·T too large for the held command), which made
  // every 100 Hz figure a safe-stopped swarm's. The in-process simulation of the same file is
  // deterministic: no timing of this machine enters.
  const fs::path dir = fresh_dir("scale-gains");
  for (const char* rate : {"100", "250", "1000"}) {
    const Outcome r = robosync("scale --out " + (dir / rate).string() + " --n 4 --rates " + rate +
                               " --duration 0.3 --domain 82 --no-plots");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const fs::path swarm = dir / rate / ("n4_" + std::string(rate) + "hz") / "swarm.yaml";
    const Outcome sim = robosync("sim " + swarm.string() + " --duration 4 -q --no-plots --out " + (dir / rate / "sim").string());
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
    const json s = read_json(dir / rate / "sim" / "summary.json");
    EXPECT_TRUE(s["converged"].get<bool>()) << rate << " Hz: " << s.dump();
    EXPECT_LT(s["max_final_tracking_error"].get<double>(), 0.05) << rate << " Hz";
  }
}

TEST(ScaleCommand, RefusesAMalformedVariantBeforeRunningAnything) {
  for (const char* bad : {"zenoh", "fastdds+fifo=0", "fastdds+fifo=x", "cyclonedds+shm", "fastdds+udp+shm", "fastdds+turbo",
                          "cyclonedds+desired=0", "cyclonedds+desired=x", "udp+shared", "fastdds+thread"}) {
    const fs::path dir = fresh_dir("scale-bad-variant");
    const Outcome r = robosync("scale --out " + dir.string() + " --n 2 --rates 100 --duration 0.5 --variants " + bad);
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_NE(r.output.find(std::string("'") + bad + "'"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "summary.json")) << bad;
  }
}

TEST(ReportCommand, SimWithReportFlagWritesAPageWithTorques) {
  const fs::path dir = fresh_dir("report-sim");
  const Outcome r = robosync("sim " + std::string(ROBOSYNC_SOURCE_DIR) + "/config/three-arms-pdplus.yaml --duration 0.5 -q --out " +
                         dir.string() + " --report");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(dir / "report.html"));
  const std::string md = slurp(dir / "report.md");
  for (const char* id : {"arm1", "arm2", "arm3", "final sync"}) EXPECT_NE(md.find(id), std::string::npos) << id;
  if (gnuplot()) {
    EXPECT_TRUE(fs::exists(dir / "report_torques.png"));
  }
}

TEST(ReportCommand, RefusesAFolderWithoutSummary) {
  const fs::path dir = fresh_dir("report-empty");
  fs::create_directories(dir);
  const Outcome r = robosync("report " + dir.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("summary.json is missing"), std::string::npos) << r.output;
}


/// A sweep's summary holds one well-formed row per point and leg.
void expect_sweep_points(const json& s, std::size_t expected) {
  ASSERT_EQ(s["points"].size(), expected) << s.dump(1);
  for (const auto& p : s["points"]) {
    EXPECT_TRUE(p["ok"].get<bool>()) << p.dump();
    EXPECT_TRUE(p["stable"].is_boolean()) << p.dump();
    if (p["diverged"].get<bool>()) {  // a diverged run is a point too: unstable, its errors null
      EXPECT_FALSE(p["stable"].get<bool>()) << p.dump();
      EXPECT_TRUE(p["rms_sync_error"].is_null()) << p.dump();
      continue;
    }
    for (const char* k : {"max_sync_error", "rms_sync_error", "max_tracking_error", "rms_tracking_error"}) {
      EXPECT_TRUE(positive(p[k])) << k << " " << p.dump();
    }
    EXPECT_LE(p["rms_sync_error"].get<double>(), p["max_sync_error"].get<double>()) << p.dump();
  }
}

TEST(SweepCommand, RunsEachPointInSimAndOverDdsAndSaysWhyNetemIsSkipped) {
  const fs::path dir = fresh_dir("sweep-delay");
  const Outcome r = robosync("sweep " + std::string(ROBOSYNC_SOURCE_DIR) + "/config/three-arms-impaired.yaml --param delay "
                             "--values 0,0.02 --legs sim,dds,netem --duration 1 --domain 191 --report --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json s = read_json(dir / "summary.json");
  EXPECT_EQ(s["tool"], "robosync sweep");
  const bool netem = !s["legs_skipped"].contains("netem");
  if (!netem) {
    EXPECT_NE(s["legs_skipped"]["netem"].get<std::string>().find("netem"), std::string::npos) << s["legs_skipped"].dump();
    EXPECT_NE(r.output.find("netem leg skipped"), std::string::npos) << r.output;
  }
  expect_sweep_points(s, netem ? 6U : 4U);
  for (const auto& p : s["points"]) {
    if (p["leg"] != "dds") continue;
    // The layer's delay shows in what the agents saw (no timing asserted beyond "it is there").
    EXPECT_GE(p["peer_age_p50_us"].get<double>(), p["value"].get<double>() * 1e6) << p.dump();
  }
  ASSERT_EQ(s["sim_vs_real"].size(), netem ? 4U : 2U);
  for (const auto& c : s["sim_vs_real"]) {
    EXPECT_TRUE(c["rms_sync_ratio"].is_number() || c["rms_sync_ratio"].is_null()) << c.dump();  // null: a diverged leg
    EXPECT_TRUE(c["stable_agrees"].is_boolean()) << c.dump();
  }
  EXPECT_EQ(robosync::testing::data_rows(dir / "sweep.csv"), s["points"].size());
  EXPECT_TRUE(fs::exists(dir / "delay_0.02" / "swarm.yaml"));
  EXPECT_TRUE(fs::exists(dir / "delay_0.02" / "dds" / "summary.json"));
  if (gnuplot()) {
    EXPECT_GT(fs::file_size(dir / "sweep_delay.png"), 1000U);
  }
  EXPECT_TRUE(fs::exists(dir / "report.html"));
  expect_report(dir, {"Sweep points", "sim / real"});
}

TEST(SweepCommand, ComparesDelayAwareCouplingOnAndOffInTheSimulation) {
  const fs::path dir = fresh_dir("sweep-loss");
  const Outcome r = robosync("sweep " + std::string(ROBOSYNC_SOURCE_DIR) + "/config/three-arms-impaired.yaml --param loss "
                             "--values 0,0.3 --legs sim --compare predict --duration 1 --no-plots --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json s = read_json(dir / "summary.json");
  expect_sweep_points(s, 4U);
  std::set<std::string> predictions;
  for (const auto& p : s["points"]) predictions.insert(p["prediction"].get<std::string>());
  EXPECT_EQ(predictions, (std::set<std::string>{"none", "kinematic"}));
  EXPECT_TRUE(s["sim_vs_real"].empty());  // no real leg
}

TEST(SweepCommand, SweepsAClockOffsetInTheSimulationAndRefusesItOverDds) {
  const fs::path dir = fresh_dir("sweep-clock");
  const std::string file = std::string(ROBOSYNC_SOURCE_DIR) + "/config/three-arms-impaired.yaml";
  // Without --legs a clock offset runs the sim leg only: clocks: is a simulation of clock errors.
  const Outcome r = robosync("sweep " + file + " --param clock_offset --values -0.002,0,0.003 --duration 1 --no-plots --out " +
                             dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json s = read_json(dir / "summary.json");
  expect_sweep_points(s, 3U);
  for (const auto& p : s["points"]) EXPECT_EQ(p["leg"], "sim") << p.dump();
  // The point's swarm file puts the offset on the first robot's clock, and the sim honours it:
  // its peers see its samples older (a clock behind) or younger (ahead) by the offset.
  const auto point = dir / "clock_offset_0.003";
  const json sim = read_json(point / "sim" / "summary.json");
  const double ahead = sim["robots"]["arm2"]["peer_age_us"]["min"].get<double>();
  const json exact = read_json(dir / "clock_offset_0" / "sim" / "summary.json");
  EXPECT_NEAR(exact["robots"]["arm2"]["peer_age_us"]["min"].get<double>() - ahead, 3000.0, 50.0) << sim.dump(2);

  const Outcome dds = robosync("sweep " + file + " --param clock_offset --values 0.001 --legs sim,dds --out " +
                               (dir / "dds").string());
  EXPECT_NE(dds.exit_code, 0);
  EXPECT_NE(dds.output.find("clock_offset runs the sim leg only"), std::string::npos) << dds.output;
}

TEST(SweepCommand, RefusesALossAboveOne) {
  const fs::path dir = fresh_dir("sweep-bad");
  const Outcome r = robosync("sweep " + std::string(ROBOSYNC_SOURCE_DIR) + "/config/three-arms-impaired.yaml --param loss "
                             "--values 0,1.5 --legs sim --out " + dir.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("1.5 is out of range for loss"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
}

}  // namespace
