// `record: true` and `robosync replay` on `robosync sim` runs (docs/record.md): the real robosync
// executable as a user runs it. Every shipped swarm's robots replay bit for bit; a what-if
// into the same file reproduces the run and into changed gains differs where it should; bad
// records and wrong swarm files are refused with what is wrong.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "process_util.hpp"

namespace robosync::testing {
namespace {

const fs::path kSource = ROBOSYNC_SOURCE_DIR;

CommandResult robosync(const std::string& args) { return run_command(std::string(ROBOSYNC_BIN) + " " + args); }

/// A copy of a shipped swarm file with `record: true` (swarm-wide) and, when given, a text replaced.
fs::path recording_copy(const std::string& name, const fs::path& dir, const std::string& from = "", const std::string& to = "") {
  std::string text = slurp(kSource / "config" / (name + ".yaml"));
  if (!from.empty()) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const fs::path f = dir / (name + ".yaml");
  std::ofstream(f) << text << "\nrecord: true\n";
  return f;
}

std::string digest_of_csvs(const fs::path& dir) {
  return run_command("cd " + dir.string() + " && LC_ALL=C sha256sum *.csv | sha256sum").output.substr(0, 64);
}

class EveryShippedSwarm : public ::testing::TestWithParam<std::string> {};

// Each robot's record replays to the same CSV rows, bit for bit, and the same step figures; and
// recording changes nothing in the run itself.
TEST_P(EveryShippedSwarm, EachRobotsRecordReplaysBitForBit) {
  const auto dir = fresh_dir("replay-" + GetParam());
  const auto file = recording_copy(GetParam(), dir);
  const auto rec = robosync("sim -q --no-plots --duration 1.5 " + file.string() + " --out " + (dir / "run").string());
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  const auto plain = robosync("sim -q --no-plots --duration 1.5 " + (kSource / "config" / (GetParam() + ".yaml")).string() +
                              " --out " + (dir / "plain").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(digest_of_csvs(dir / "run"), digest_of_csvs(dir / "plain")) << "recording changed the run";

  const auto s = read_json(dir / "run/summary.json");
  for (const auto& [id, r] : s["robots"].items()) {
    ASSERT_TRUE(r.contains("record")) << id;
    EXPECT_EQ(r["record"]["frames_lost"].get<int>(), 0) << id;
    EXPECT_EQ(r["record"]["frames_written"].get<long>(), s["steps"].get<long>()) << id;
    const auto out = dir / "replay" / id;
    const auto rp = robosync("replay -q --no-plots " + (dir / "run" / (id + ".rec")).string() + " --out " + out.string() + " --check");
    EXPECT_EQ(rp.exit_code, 0) << id << ": " << rp.output;
    EXPECT_NE(rp.output.find("check: identical to the recorded run"), std::string::npos) << rp.output;
    EXPECT_TRUE(fs::exists(out / "summary.json")) << "robosync report's input";
  }
  fs::remove_all(dir);
}

std::vector<std::string> shipped() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(kSource / "config")) {
    if (e.path().extension() == ".yaml" && e.path().stem() != "ring-1000") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Configs, EveryShippedSwarm, ::testing::ValuesIn(shipped()), [](const auto& param_info) {
  std::string n = param_info.param;
  std::replace(n.begin(), n.end(), '-', '_');
  return n;
});

TEST(Replay, AWhatIfIntoTheSameFileReproducesTheRunAndIntoOtherGainsDiffersAndIsReported) {
  const auto dir = fresh_dir("whatif");
  const auto file = recording_copy("three-arms-impaired", dir);
  ASSERT_EQ(robosync("sim -q --no-plots --duration 3 " + file.string() + " --out " + (dir / "run").string()).exit_code, 0);
  const auto rec = (dir / "run/arm2.rec").string();

  // The arm simulated from the recorded initial state under the same controller: the same run.
  const auto same = robosync("replay -q --no-plots " + rec + " --swarm " + file.string() + " --out " + (dir / "same").string() + " --check");
  EXPECT_EQ(same.exit_code, 0) << same.output;
  EXPECT_NE(same.output.find("check: identical"), std::string::npos) << same.output;

  // Stiffer gains: the command, and with it the logged acceleration under it, differ from the first step.
  fs::create_directories(dir / "other");
  const auto other = recording_copy("three-arms-impaired", dir / "other", "kp: [30, 30]", "kp: [60, 60]");
  const auto changed = robosync("replay -q " + rec + " --swarm " + other.string() + " --out " + (dir / "whatif").string() + " --check");
  EXPECT_EQ(changed.exit_code, 1) << changed.output;
  EXPECT_NE(changed.output.find("check: DIFFERENT from the recorded run: step 0 (t = 0.000000 s), ddq1"), std::string::npos)
      << changed.output;

  // Both runs side by side for robosync report: the recorded agent's view (a plain replay) and the what-if.
  const auto s = read_json(dir / "whatif/summary.json");
  EXPECT_EQ(s["tool"], "robosync replay");
  EXPECT_TRUE(s["what_if"].get<bool>());
  ASSERT_TRUE(s["robots"].contains("arm2 (recorded)")) << s.dump(2);
  ASSERT_TRUE(s["robots"].contains("arm2 (what-if)")) << s.dump(2);
  const double recorded = s["robots"]["arm2 (recorded)"]["rms_tracking_error"].get<double>();
  const double what_if = s["robots"]["arm2 (what-if)"]["rms_tracking_error"].get<double>();
  EXPECT_NE(recorded, what_if);
  EXPECT_GT(recorded, 0.0);
  const auto report = robosync("report " + (dir / "whatif").string());
  ASSERT_EQ(report.exit_code, 0) << report.output;
  const std::string md = slurp(dir / "whatif/report.md");
  EXPECT_NE(md.find("| arm2 (recorded) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| arm2 (what-if) |"), std::string::npos) << md;
  fs::remove_all(dir);
}

// A robot whose clock is off and drifts (clocks:, as on another host): its step read that clock,
// the record kept the readings, and a replay of the whole run folder is the run.
TEST(Replay, ARunWithARobotOnAnotherClockReplaysBitForBitFromItsFolder) {
  const auto dir = fresh_dir("replay-clock");
  const auto file = recording_copy("three-arms-pdplus", dir);
  std::ofstream(file, std::ios::app) << "clocks:\n  arm2: {offset: 0.003, drift_ppm: 50}\n";
  ASSERT_EQ(robosync("sim -q --no-plots --duration 2 " + file.string() + " --out " + (dir / "run").string()).exit_code, 0);
  const auto r = robosync("replay -q --no-plots " + (dir / "run").string() + " --out " + (dir / "replay").string() + " --check");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("3 replayed identical to the recorded run, 0 different or refused"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(Replay, BadRecordsAndSwarmFilesThatDoNotFitAreRefusedWithWhatIsWrong) {
  const auto dir = fresh_dir("bad-records");
  const auto file = recording_copy("three-arms-pdplus", dir);
  ASSERT_EQ(robosync("sim -q --no-plots --duration 0.5 " + file.string() + " --out " + (dir / "run").string()).exit_code, 0);
  const auto rec = dir / "run/arm1.rec";

  // Not a record at all.
  const auto csv = robosync("replay " + (dir / "run/arm1.csv").string() + " --out " + (dir / "r1").string());
  EXPECT_EQ(csv.exit_code, 2) << csv.output;
  EXPECT_NE(csv.output.find("arm1.csv: not a robosync record"), std::string::npos) << csv.output;

  // Another robot's swarm file: it has no arm1, or an arm1 of another joint count.
  const auto seed_c = robosync("replay " + rec.string() + " --swarm " + (kSource / "config/three-redundant.yaml").string() +
                               " --out " + (dir / "r2").string());
  EXPECT_NE(seed_c.exit_code, 0);
  EXPECT_NE(seed_c.output.find("records robot 'arm1', which"), std::string::npos) << seed_c.output;

  // Cut short (a killed writer): replayed up to its last complete step, and those steps still check.
  const std::string bytes = slurp(rec);
  const fs::path cut = dir / "run/cut/arm1.rec";
  fs::create_directories(cut.parent_path());
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 3 / 5);
  fs::copy_file(dir / "run/arm1.csv", dir / "run/cut/arm1.csv");
  const auto truncated = robosync("replay -q --no-plots " + cut.string() + " --out " + (dir / "r3").string() + " --check");
  EXPECT_EQ(truncated.exit_code, 0) << truncated.output;
  EXPECT_NE(truncated.output.find("replayed up to its last complete step"), std::string::npos) << truncated.output;
  EXPECT_NE(truncated.output.find("lie past the record's last step: not compared"), std::string::npos) << truncated.output;

  // A folder with no record in it.
  const auto none = robosync("replay " + (dir / "r3").string() + " --out " + (dir / "r5").string());
  EXPECT_EQ(none.exit_code, 2) << none.output;
  EXPECT_NE(none.output.find("no <id>.rec in"), std::string::npos) << none.output;

  // The recorded run's own folder as --out would overwrite what the replay is checked against.
  const auto over = robosync("replay " + rec.string() + " --out " + (dir / "run").string());
  EXPECT_NE(over.exit_code, 0);
  EXPECT_NE(over.output.find("is the recorded run's folder"), std::string::npos) << over.output;

  // A record whose header is damaged.
  std::string damaged = bytes;
  damaged[40] = static_cast<char>(damaged[40] ^ 0x20);
  fs::create_directories(dir / "run/damaged");
  std::ofstream(dir / "run/damaged/arm1.rec", std::ios::binary) << damaged;
  const auto bad = robosync("replay " + (dir / "run/damaged/arm1.rec").string() + " --out " + (dir / "r4").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("no header (a frame with a wrong checksum"), std::string::npos) << bad.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace robosync::testing
