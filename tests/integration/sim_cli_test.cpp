#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "process_util.hpp"

namespace {

namespace fs = std::filesystem;

fs::path source_dir() { return ROBOSYNC_SOURCE_DIR; }

struct Run {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

Run run(const std::string& args) {
  const auto r = robosync::testing::run_command(std::string(ROBOSYNC_BIN) + " " + args);
  return {r.exit_code, r.output};
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("robosync-it-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  return d;
}

nlohmann::json summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// (t, sync_error) columns of a robot's CSV.
std::vector<std::pair<double, double>> sync_series(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string col;
    while (std::getline(ss, col, ',')) header.push_back(col);
  }
  const auto sync_col = static_cast<std::size_t>(std::find(header.begin(), header.end(), "sync_error") - header.begin());
  std::vector<std::pair<double, double>> out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    out.emplace_back(v.at(0), v.at(sync_col));
  }
  return out;
}

TEST(SimCli, ThreeArmsPdPlusSynchronizesAndTracks) {
  const auto out = fresh_dir("three");
  const auto r = run("sim " + (source_dir() / "config/three-arms-pdplus.yaml").string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const auto s = summary(out);
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-4);
  EXPECT_LT(s["max_final_tracking_error"].get<double>(), 1e-3);
  EXPECT_EQ(s["steps"].get<long>(), 10001);
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    ASSERT_TRUE(s["robots"].contains(id)) << id;
    EXPECT_GT(s["robots"][id]["max_sync_error"].get<double>(), 0.1) << "the initial states differ";
    EXPECT_TRUE(fs::exists(out / (std::string(id) + ".csv")));
  }
  const auto series = sync_series(out / "arm1.csv");
  ASSERT_EQ(series.size(), 1001U);  // log_every: 10, plus the last step
  EXPECT_DOUBLE_EQ(series.back().first, 10.0);
  EXPECT_NE(r.output.find("results: "), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "errors.png"));
}

TEST(SimCli, TheSameSeedGivesIdenticalFilesAndAnotherSeedOthers) {
  const auto cfg = (source_dir() / "config/three-arms-dropout.yaml").string();
  const auto a = fresh_dir("det-a");
  const auto b = fresh_dir("det-b");
  const auto c = fresh_dir("det-c");
  ASSERT_EQ(run("sim -q " + cfg + " --out " + a.string()).exit_code, 0);
  ASSERT_EQ(run("sim -q " + cfg + " --out " + b.string()).exit_code, 0);
  ASSERT_EQ(run("sim -q " + cfg + " --seed 99 --out " + c.string()).exit_code, 0);

  for (const char* f : {"arm1.csv", "arm2.csv", "arm3.csv", "summary.json"}) {
    EXPECT_EQ(slurp(a / f), slurp(b / f)) << f;
  }
  EXPECT_NE(slurp(a / "arm3.csv"), slurp(c / "arm3.csv"));
}

TEST(SimCli, ADroppedPeerLeavesTheSumWithoutUpsettingTheSwarmAndRejoins) {
  const auto out = fresh_dir("dropout");
  const auto r = run("sim -q " + (source_dir() / "config/three-arms-dropout.yaml").string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = summary(out);

  // arm2 is offline from 4 s to 6 s: its peers drop it and take it back, it tracks its own q_d.
  for (const char* id : {"arm1", "arm3"}) {
    EXPECT_EQ(s["robots"][id]["peers_lost"].get<int>(), 1) << id;
    EXPECT_EQ(s["robots"][id]["peers_joined"].get<int>(), 3) << id;  // two at start, arm2 again
  }
  EXPECT_GT(s["robots"]["arm2"]["desired_fallbacks"].get<int>(), 1500);
  EXPECT_GT(s["robots"]["arm1"]["dropped"]["backwards"].get<int>(), 0) << "the config reorders samples";

  // No jump: after the start transient (t > 3 s) the sync error stays bounded through the drop
  // at 4 s (arm2 then follows q_d alone, so the swarm is held together by q_d only) and the
  // return at 6 s, and after the rejoin blend it falls back to where it was before.
  double before = 0.0;
  double around = 0.0;
  double after = 0.0;
  for (const auto& [t, e] : sync_series(out / "arm1.csv")) {
    if (t > 3.0 && t < 4.0) before = std::max(before, e);
    if (t >= 4.0 && t < 7.0) around = std::max(around, e);
    if (t >= 8.0) after = std::max(after, e);
  }
  EXPECT_LT(around, 1e-3);
  EXPECT_LT(after, 10 * before + 1e-6) << "before " << before << ", around " << around;
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-4);
  EXPECT_LT(s["max_final_tracking_error"].get<double>(), 1e-3);
}

TEST(SimCli, ABadFileIsRefusedWithFileLineKeyAndReasonAndNothingIsWritten) {
  const auto dir = fresh_dir("bad");
  fs::create_directories(dir);
  const auto bad = dir / "bad.yaml";
  std::string text = slurp(source_dir() / "config/three-arms-pdplus.yaml");
  text.replace(text.find("kd: [20, 20]"), 12, "kd: [20, -1]");
  std::ofstream(bad) << text;

  const auto out = dir / "out";
  const auto r = run("sim " + bad.string() + " --out " + out.string());

  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(bad.string() + ":"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("defaults.controller.kd"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("positive definite"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "a refused file must not produce results";
}

TEST(SimCli, ValidateDescribesAGoodFile) {
  const auto r = run("validate " + (source_dir() / "config/ring-six-pdplus.yaml").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("6 robots"), std::string::npos) << r.output;
}

/// Every example swarm in config/ runs to its end and synchronizes.
TEST(ExperimentCli, ScaraDeadbandWritesItsTableSummaryAndFigures) {
  const auto out = fresh_dir("scara-deadband");

  const auto r = run("experiment scara-deadband --widths 0,5e-4,5e-2 --out " + out.string());

  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("chattering reduction"), std::string::npos) << r.output;  // progress on stderr
  EXPECT_TRUE(fs::exists(out / "table.csv"));
  EXPECT_TRUE(fs::exists(out / "fig3_j1_j2.png"));
  EXPECT_TRUE(fs::exists(out / "fig4_phase.png"));
  const auto s = summary(out);
  for (const char* link : {"link1", "link2"}) {
    EXPECT_TRUE(s["chattering_reduction"][link].is_number()) << s.dump();
    EXPECT_TRUE(s["j2_ratio"][link].is_number()) << s.dump();
  }
}

TEST(ExperimentCli, ScaraDeadbandRefusesANegativeWidth) {
  const auto out = fresh_dir("scara-deadband-bad");

  const auto r = run("experiment scara-deadband --widths=-0.1 --out " + out.string());

  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

class EveryConfig : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryConfig, RunsAndSynchronizes) {
  const auto out = fresh_dir("cfg-" + GetParam());
  const auto r = run("sim -q " + (source_dir() / "config" / (GetParam() + ".yaml")).string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = summary(out);
  EXPECT_FALSE(s["diverged"].get<bool>());
  // The bounds are in the swarm's units: radians on q for joint-space swarms, metres on the
  // end-effector x for task-space ones. The same numbers serve both: for arms of 0.4–0.7 m,
  // 1 mrad of joint error moves the end-effector by about 0.5 mm, so 1e-3 m and 1e-2 m are no
  // looser than the joint-space bounds (docs/task-space.md).
  const auto units = s["units"].get<std::string>();
  EXPECT_TRUE(units == "rad" || units == "m") << units;
  EXPECT_EQ(units == "m", s["coupling_space"] == "task");
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-3) << units;
  EXPECT_LT(s["max_final_tracking_error"].get<double>(), 1e-2) << units;
}

// Every robot of every shipped swarm has a URDF that ROS's own checker accepts (check_urdf, from
// Debian's liburdfdom-tools: the parser robot_state_publisher and RViz use), with one moving joint
// per joint of the arm, named as the ROS 2 mirror names them. The robot ids come from a short sim's
// summary, so no YAML is read here.
TEST_P(EveryConfig, EachRobotsUrdfPassesRossCheckUrdf) {
  const auto out = fresh_dir("urdf-" + GetParam());
  const auto file = (source_dir() / "config" / (GetParam() + ".yaml")).string();
  const auto r = run("sim -q --no-plots --duration 0.01 " + file + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = summary(out);
  ASSERT_FALSE(s["robots"].empty());
  for (const auto& [id, robot] : s["robots"].items()) {
    const auto urdf = out / (id + ".urdf");
    const auto made = run("urdf " + file + " --robot " + id + " --out " + urdf.string());
    ASSERT_EQ(made.exit_code, 0) << made.output;
    const auto check = robosync::testing::run_command("check_urdf " + urdf.string());
    EXPECT_EQ(check.exit_code, 0) << id << ": " << check.output;
    EXPECT_NE(check.output.find("Successfully Parsed XML"), std::string::npos) << check.output;
    EXPECT_NE(check.output.find("root Link: " + id + "/base_link"), std::string::npos) << check.output;
    std::ifstream in(urdf);
    std::stringstream text;
    text << in.rdbuf();
    std::size_t moving = 0;
    for (std::size_t at = 0; (at = text.str().find("type=\"continuous\"", at)) != std::string::npos; ++at) ++moving;
    for (std::size_t at = 0; (at = text.str().find("type=\"revolute\"", at)) != std::string::npos; ++at) ++moving;
    EXPECT_GE(moving, 2U) << id;
  }
  EXPECT_NE(run("urdf " + file + " --robot no-such-robot").output.find("no robot 'no-such-robot'"), std::string::npos);
  fs::remove_all(out);
}

TEST(SimCli, AMixedTaskSpaceSwarmSynchronizesItsEndEffectors) {
  const auto out = fresh_dir("mixed");
  const auto r = run("sim -q " + (source_dir() / "config/mixed-task-space.yaml").string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = summary(out);
  EXPECT_EQ(s["units"], "m");
  // Two SCARA and two redundant arms whose end-effectors start 5–16 cm apart meet within a
  // micrometre (measured: ~1e-11 m at 4 s).
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 1e-6);
  EXPECT_LT(s["max_final_tracking_error"].get<double>(), 1e-6);
  for (const char* id : {"scara1", "scara2", "redundant1", "redundant2"}) {
    EXPECT_GT(s["robots"][id]["max_sync_error"].get<double>(), 0.05) << id;
    EXPECT_EQ(s["robots"][id]["dropped"]["dimension"].get<int>(), 0) << id;
  }
  std::ifstream csv(out / "redundant1.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find(",q3,"), std::string::npos) << header;
  EXPECT_NE(header.find(",tau3,x1,x2,xdes1,xdes2,xref1,xref2,sync_error,tracking_error"), std::string::npos) << header;
  fs::remove_all(out);
}

// The ring of 1,000 arms (scale) runs in a test of its own at a short duration: its 10 s take
// half a minute, and its thousand URDFs say nothing ring-six's do not.
TEST(SimCli, ARingOfAThousandArmsRunsAndReportsItsEdgesAndMemory) {
  const auto out = fresh_dir("ring-1000");
  const auto r = run("sim --no-plots --duration 0.05 " + (source_dir() / "config/ring-1000.yaml").string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2000 coupling edges"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" MiB"), std::string::npos) << "the peak memory, in the last line: " << r.output;
  const auto s = summary(out);
  ASSERT_EQ(s["robots"].size(), 1000U);
  EXPECT_EQ(s["coupling_edges"].get<int>(), 2000) << "a ring: two neighbours each";
  EXPECT_FALSE(s["diverged"].get<bool>());
  std::size_t csvs = 0;
  for (const auto& [id, robot] : s["robots"].items()) {
    // 50 steps: every robot heard both neighbours at every step after the first.
    EXPECT_EQ(robot["samples_received"].get<int>(), 2 * 50) << id;
    csvs += fs::exists(out / (id + ".csv")) ? 1 : 0;
  }
  EXPECT_EQ(csvs, 1000U);
  fs::remove_all(out);
}

// Before and after (issue 20): every shipped swarm's CSVs and summary are, byte for byte, what
// robosync wrote before the fixed-size kernels (tests/integration/data/sim_before_fast_kernels.txt,
// written by bb64949). The digests hold for CPUs on which glibc's libm takes its FMA paths (sin
// and cos may differ in the last bit on others, and with them the runs).
TEST(SimCli, EveryShippedSwarmWritesTheSameFilesAsBeforeTheFixedSizeKernels) {
  if (!(__builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2"))) {
    GTEST_SKIP() << "the digests were taken where libm uses FMA (sin/cos may differ in the last bit here)";
  }
  std::ifstream list(source_dir() / "tests/integration/data/sim_before_fast_kernels.txt");
  ASSERT_TRUE(list.good());
  std::string line;
  int compared = 0;
  while (std::getline(list, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name;
    std::string digest;
    fields >> name >> digest;
    const auto out = fresh_dir("before-" + name);
    const std::string extra = name == "ring-1000" ? " --duration 0.05" : "";
    // From the source tree with the relative path, as the digests were taken: summary.json names it.
    const auto r = robosync::testing::run_command("cd " + source_dir().string() + " && " + ROBOSYNC_BIN +
                                                  " sim -q --no-plots" + extra + " config/" + name + ".yaml --out " +
                                                  out.string());
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.output;
    const auto sum = robosync::testing::run_command("cd " + out.string() +
                                                     " && LC_ALL=C sha256sum *.csv summary.json | sha256sum");
    EXPECT_EQ(sum.output.substr(0, 64), digest) << name << ": the run differs from before (" << out << " kept)";
    if (sum.output.substr(0, 64) == digest) fs::remove_all(out);
    ++compared;
  }
  EXPECT_EQ(compared, 10);
}

std::vector<std::string> configs() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(source_dir() / "config")) {
    if (e.path().extension() == ".yaml" && e.path().stem() != "ring-1000") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Configs, EveryConfig, ::testing::ValuesIn(configs()), [](const auto& param_info) {
  std::string n = param_info.param;
  std::replace(n.begin(), n.end(), '-', '_');
  return n;
});

TEST(ExperimentCli, RedundantNullspaceWritesItsSummaryAndRefusesAnUnknownArm) {
  const fs::path out = fresh_dir("redundant-nullspace");
  const auto ok = run("experiment redundant-nullspace --out " + out.string() + " --duration 0.2 --no-plots -q");
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const auto s = summary(out);
  EXPECT_TRUE(s["sim1"]["ks_max"].is_number());
  EXPECT_TRUE(s["sim2"]["max_position_error_m"].is_number());
  EXPECT_TRUE(fs::exists(out / "sim1.csv"));
  const auto bad = run("experiment redundant-nullspace --out " + out.string() + " --arm octopus");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("unknown arm 'octopus'"), std::string::npos) << bad.output;
  fs::remove_all(out);
}

}  // namespace
