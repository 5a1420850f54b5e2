// Records of real agent processes on Fast DDS (docs/record.md): a launched swarm on an impaired
// network replays bit for bit, agent by agent; a SIGKILLed agent's record replays up to its last
// complete step; a full disk loses frames, not the loop; recording on and off side by side in one
// run (figures reported, not asserted).
// Each test on a DDS domain of its own, one at a time with the other process tests.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>

#include "process_util.hpp"

namespace robosync::testing {
namespace {

const fs::path kSource = ROBOSYNC_SOURCE_DIR;

CommandResult replay_check(const fs::path& rec, const fs::path& out) {
  return run_command(std::string(ROBOSYNC_BIN) + " replay -q --no-plots " + rec.string() + " --out " + out.string() + " --check");
}

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The impaired demo (10 ms, 2 ms jitter, 5 % loss on every link, applied to the DDS samples):
// messy inputs. arm1 and arm2 record, arm3 does not, so the run shows what recording costs.
TEST(RecordProcesses, ALaunchedImpairedSwarmReplaysBitForBitAgentByAgent) {
  const auto dir = fresh_dir("record-launch");
  const auto copy = unique_copy(kSource / "config/three-arms-impaired.yaml", dir);
  std::string text = slurp(copy);
  text = replace_once(text, "duration: 10.0", "duration: 4.0");
  text = replace_once(text, "{id: arm1,", "{id: arm1, record: true,");
  text = replace_once(text, "{id: arm2,", "{id: arm2, record: true,");
  std::ofstream(copy) << text;
  Process launch(ROBOSYNC_BIN, {"launch", copy.string(), "--out", (dir / "run").string(), "--domain", "140", "--no-plots"},
                 dir / "launch.log");
  ASSERT_EQ(launch.wait(120), 0) << launch.output();

  for (const char* id : {"arm1", "arm2"}) {
    const auto j = read_json(dir / "run" / (std::string(id) + ".json"));
    ASSERT_TRUE(j.contains("record")) << id;
    EXPECT_EQ(j["record"]["frames_lost"].get<int>(), 0) << id;
    EXPECT_EQ(j["record"]["frames_written"].get<long>(), j["steps"].get<long>()) << id;
    EXPECT_GT(j["impairment"]["links"]["arm3"]["lost"].get<long>(), 0) << id << ": the inputs were impaired";
    const auto r = replay_check(dir / "run" / (std::string(id) + ".rec"), dir / "replay" / id);
    EXPECT_EQ(r.exit_code, 0) << id << ": " << r.output;
    EXPECT_NE(r.output.find("check: identical to the recorded run"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "run/arm3.rec")) << "arm3 does not record";
  // The whole run folder at once: every record in it.
  const auto all = replay_check(dir / "run", dir / "replay-all");
  EXPECT_EQ(all.exit_code, 0) << all.output;
  EXPECT_NE(all.output.find("replay: 2 records of " + (dir / "run").string() + ": 2 replayed identical to the recorded run, 0 different or refused"),
            std::string::npos)
      << all.output;
  // Recording on (arm1, arm2) and off (arm3), same run: reported, not asserted (the machine is shared).
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    const auto j = read_json(dir / "run" / (std::string(id) + ".json"));
    std::printf("recording %-3s %s: %ld steps, %ld overruns, %ld late wake-ups, wake-up lateness p50 %.1f us p99 %.1f us max %.1f us, cpu %.3f s\n",
                j.contains("record") ? "on" : "off", id, j["steps"].get<long>(), j["overruns"].get<long>(),
                j["late_wakeups"].get<long>(), j["wakeup_lateness_us"]["p50"].get<double>(),
                j["wakeup_lateness_us"]["p99"].get<double>(), j["wakeup_lateness_us"]["max"].get<double>(),
                j["cpu_run_s"].get<double>());
  }
  fs::remove_all(dir);
}

TEST(RecordProcesses, ASigkilledAgentsRecordReplaysUpToItsLastCompleteStep) {
  const auto dir = fresh_dir("record-kill");
  const auto file = test_swarm(dir, "record-kill", 141, 6.0, 0.2);
  std::ofstream(file, std::ios::app) << "record: true\n";
  std::vector<std::unique_ptr<Process>> agents;
  for (const char* r : {"arm1", "arm2", "arm3"}) {
    agents.push_back(std::make_unique<Process>(ROBOSYNC_AGENT_BIN, std::vector<std::string>{"--swarm", file.string(), "--robot", r, "--out", dir.string()},
                                               dir / (std::string(r) + ".log")));
  }
  Process coordinator(ROBOSYNC_COORDINATOR_BIN, {"--swarm", file.string()}, dir / "coordinator.log");
  ASSERT_TRUE(coordinator.wait_for_output("starts in", 40)) << coordinator.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));
  agents[1]->kill(SIGKILL);
  const std::int64_t killed_at = monotonic_ns();
  EXPECT_EQ(agents[0]->wait(30), 0) << agents[0]->output();
  EXPECT_EQ(agents[2]->wait(30), 0) << agents[2]->output();
  EXPECT_EQ(coordinator.wait(30), 0) << coordinator.output();

  const auto r = replay_check(dir / "arm2.rec", dir / "replay");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("check: identical to the recorded run"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("replayed up to its last complete step"), std::string::npos) << r.output;
  // It loses at most the last fraction of a second: the writer is handed the frames every status
  // period (0.1 s), so the record reaches to within a few periods of the kill.
  const auto replayed = read_json(dir / "replay/arm2.json");
  const auto arm1 = read_json(dir / "arm1.json");
  const double killed_t = static_cast<double>(killed_at - arm1["start_time_ns"].get<std::int64_t>()) * 1e-9;
  const double last_t = static_cast<double>(replayed["steps"].get<long>() - 1) * kTestPeriod;
  std::printf("killed at t = %.3f s; the record replays to t = %.3f s (%ld steps)\n", killed_t, last_t, replayed["steps"].get<long>());
  EXPECT_GT(last_t, killed_t - 0.5) << "the record lost more than half a second";
  EXPECT_LE(last_t, killed_t + 0.01);
  fs::remove_all(dir);
}

// A full disk loses record frames (counted, with the error), never the loop; the record stays
// readable up to its first lost step and replays that far bit for bit.
TEST(RecordProcesses, AFullDiskLosesRecordFramesNotTheLoopAndTheRecordReplaysUpToTheFirstLoss) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  const auto dir = fresh_dir("record-full-disk");
  const auto file = test_swarm(dir, "record-full-disk", 142, 4.0, 0.2);
  std::ofstream(file, std::ios::app) << "record: true\n";
  // 1 MB: three records of ~0.24 MB/s each (500 Hz) fill it about a second into the run.
  const auto small = dir / "small";
  const SmallDisk disk(small, "1m", "robosync-record-full");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here: " << disk.error();
  const auto run = small / "run";
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", run.string(), "--no-plots"}, dir / "launch.log");
  ASSERT_EQ(launch.wait(120), 0) << launch.output();

  std::uint64_t lost = 0;
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    const auto j = read_json(run / (std::string(id) + ".json"));
    EXPECT_TRUE(j["completed"].get<bool>()) << id << ": the control loop stopped";
    lost += j["record"]["frames_lost"].get<std::uint64_t>();
    if (j["record"]["frames_lost"].get<std::uint64_t>() == 0) continue;
    EXPECT_NE(j["record"]["error"].get<std::string>().find(std::string(id) + ".rec: No space left on device (errno 28)"), std::string::npos)
        << j["record"].dump();
    const auto r = replay_check(run / (std::string(id) + ".rec"), dir / "replay" / id);
    EXPECT_EQ(r.exit_code, 0) << id << ": " << r.output;
    EXPECT_NE(r.output.find("check: identical to the recorded run"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("replayed up to its last complete step"), std::string::npos) << r.output;
    const auto replayed = read_json(dir / "replay" / id / (std::string(id) + ".json"));
    EXPECT_GT(replayed["steps"].get<long>(), 0) << id;
    EXPECT_LT(replayed["steps"].get<long>(), j["steps"].get<long>()) << id;
  }
  EXPECT_GT(lost, 0U) << "the disk never filled: make the tmpfs smaller";
}

}  // namespace
}  // namespace robosync::testing
