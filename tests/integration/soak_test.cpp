// A bounded soak of a real swarm under churn: arm2 and arm3 are SIGKILLed and restarted at
// seeded random instants for the whole run while arm1 and the coordinator live throughout. No
// process may crash, no CSV may lose a row (the seq column is continuous in every file), and
// arm1's and the coordinator's memory (RSS), file descriptors and threads, sampled from /proc,
// stay flat. ROBOSYNC_SOAK_SECONDS and ROBOSYNC_SOAK_SEED override the defaults (90 s, fixed).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <random>

#include "process_util.hpp"

namespace robosync::testing {
namespace {

struct ProcSample {
  double t = 0.0;  // s since the run started
  long rss_kib = 0;
  long fds = 0;
  long threads = 0;
};

ProcSample sample_proc(pid_t pid, double t) {
  ProcSample s;
  s.t = t;
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) s.rss_kib = std::stol(line.substr(6));
    if (line.rfind("Threads:", 0) == 0) s.threads = std::stol(line.substr(8));
  }
  std::error_code ec;
  for (auto it = fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    ++s.fds;
  }
  return s;
}

/// The seq column of a CSV. `cut`: the writer was SIGKILLed, so its last line may be a partial
/// one (the buffer reaches the disk in blocks): it is left out.
std::vector<long> seq_column(const fs::path& csv, bool cut) {
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  const std::size_t cols = static_cast<std::size_t>(std::count(header.begin(), header.end(), ',')) + 1;
  EXPECT_EQ(header.substr(header.size() - 4), ",seq") << csv;
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  if (cut && !lines.empty()) lines.pop_back();
  std::vector<long> seq;
  for (const auto& line : lines) {
    EXPECT_EQ(static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1, cols) << csv << ": " << line;
    seq.push_back(std::stol(line.substr(line.rfind(',') + 1)));
  }
  return seq;
}

double env_or(const char* name, double dflt) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::stod(v) : dflt;
}

struct Figures {
  ProcSample base, last;
  long rss_max = 0, fds_max = 0, threads_max = 0, fds_min = 1 << 30, threads_min = 1 << 30;
};

Figures flatness(const std::vector<ProcSample>& samples, double warmup_s) {
  Figures f;
  bool first = true;
  for (const auto& s : samples) {
    if (s.t < warmup_s || s.rss_kib == 0) continue;
    if (first) f.base = s;
    first = false;
    f.last = s;
    f.rss_max = std::max(f.rss_max, s.rss_kib);
    f.fds_max = std::max(f.fds_max, s.fds);
    f.fds_min = std::min(f.fds_min, s.fds);
    f.threads_max = std::max(f.threads_max, s.threads);
    f.threads_min = std::min(f.threads_min, s.threads);
  }
  return f;
}

TEST(Soak, ASwarmUnderChurnKeepsEveryLogRowAndItsResourcesFlat) {
  const double duration = env_or("ROBOSYNC_SOAK_SECONDS", 90.0);
  const auto seed = static_cast<std::uint32_t>(env_or("ROBOSYNC_SOAK_SEED", 20261213));
  std::mt19937 rng(seed);
  const auto out = fresh_dir("soak");
  const double period = kTestPeriod;
  const auto file = test_swarm(out, "soak", 185, duration);
  {
    std::string text = slurp(file);
    text.replace(text.find("log_every: 10"), 13, "log_every: 1");  // every step a row: every gap shows
    std::ofstream(file) << text;
  }
  const long last_step = std::lround(duration / period);

  struct Run {
    std::string robot;
    fs::path dir;
    std::unique_ptr<Process> p;
    bool killed = false;
  };
  std::vector<Run> runs;
  std::map<std::string, int> incarnations;
  auto start = [&](const std::string& robot) {
    const auto dir = out / (robot + "-" + std::to_string(incarnations[robot]++));
    fs::create_directories(dir);
    runs.push_back({robot, dir,
                    std::make_unique<Process>(ROBOSYNC_AGENT_BIN,
                                              std::vector<std::string>{"--swarm", file.string(), "--robot", robot, "--out",
                                                                       dir.string()},
                                              dir / (robot + ".log"))});
    return runs.size() - 1;
  };
  for (const char* r : {"arm1", "arm2", "arm3"}) start(r);
  Process coordinator(ROBOSYNC_COORDINATOR_BIN, {"--swarm", file.string()}, out / "coordinator.log");
  ASSERT_TRUE(coordinator.wait_for_output("starts in", 40)) << coordinator.output();
  const auto t0 = monotonic_ns();
  auto elapsed = [&] { return static_cast<double>(monotonic_ns() - t0) * 1e-9; };

  std::vector<ProcSample> arm1_samples, coordinator_samples;
  std::uniform_real_distribution<double> gap(3.0, 7.0), downtime(0.3, 1.5);
  std::uniform_int_distribution<int> pick(0, 1);
  double next_churn = gap(rng), next_sample = 0.0;
  int churns = 0;
  while (elapsed() < duration - 4.0) {
    const double t = elapsed();
    if (t >= next_sample) {
      arm1_samples.push_back(sample_proc(runs[0].p->pid(), t));
      coordinator_samples.push_back(sample_proc(coordinator.pid(), t));
      next_sample += 1.0;
    }
    if (t >= next_churn) {
      const std::string victim = pick(rng) == 0 ? "arm2" : "arm3";
      auto it = std::find_if(runs.rbegin(), runs.rend(), [&](const Run& r) { return r.robot == victim; });
      ASSERT_TRUE(it->p->running()) << victim << " died on its own:\n" << it->p->output();
      it->p->kill(SIGKILL);
      it->killed = true;
      EXPECT_EQ(it->p->wait(10), -SIGKILL);
      std::this_thread::sleep_for(std::chrono::duration<double>(downtime(rng)));
      start(victim);
      ++churns;
      next_churn = elapsed() + gap(rng);
    }
    ASSERT_TRUE(runs[0].p->running()) << "arm1 died:\n" << runs[0].p->output();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  for (auto& r : runs) {
    if (!r.killed) {
      EXPECT_EQ(r.p->wait(40), 0) << r.dir << ":\n" << r.p->output();
    }
  }
  EXPECT_EQ(coordinator.wait(30), 0) << coordinator.output();
  EXPECT_GE(churns, static_cast<int>(duration / 10.0)) << "seed " << seed;

  // No lost rows: in every CSV, every complete row follows its predecessor by one step; a run
  // that finished logged through the last step from the one it joined at.
  for (const auto& r : runs) {
    const auto csv = r.dir / (r.robot + ".csv");
    if (!fs::exists(csv)) {
      EXPECT_TRUE(r.killed) << csv << " missing";
      continue;
    }
    const auto seq = seq_column(csv, r.killed);
    for (std::size_t i = 1; i < seq.size(); ++i) {
      ASSERT_EQ(seq[i], seq[i - 1] + 1) << csv << ": a row lost after seq " << seq[i - 1];
    }
    if (!r.killed) {
      const auto j = read_json(r.dir / (r.robot + ".json"));
      ASSERT_FALSE(seq.empty()) << csv;
      EXPECT_EQ(seq.front(), j["first_step"].get<long>()) << csv;
      EXPECT_EQ(seq.back(), last_step) << csv;
      EXPECT_TRUE(j["completed"].get<bool>()) << csv;
    } else {
      // Rows reach the disk every status period: a kill loses at most the last 0.1 s.
      EXPECT_FALSE(seq.empty()) << csv << ": nothing flushed before the kill";
    }
  }
  const auto arm1 = read_json(runs[0].dir / "arm1.json");
  EXPECT_GE(arm1["peers_restarted"].get<int>(), churns - 1) << "arm1 saw (nearly) every restart";
  // Not asserted: on a machine loaded far beyond its cores, wake-ups run tens of ms late, the
  // sampled PD+ loop goes unstable and the agents stop themselves (state_not_finite) — the safe
  // stop doing its job, not a crash. The soak is about the process: it keeps running either way.
  std::printf("soak: arm1 safe stop: %s, wake-up lateness p99 %.0f us, max %.0f us\n", arm1["safe_stop"].dump().c_str(),
              arm1["wakeup_lateness_us"]["p99"].get<double>(), arm1["wakeup_lateness_us"]["max"].get<double>());

  // Flat: after a warm-up (discovery, first restarts), no growth with the churn cycles.
  for (const auto& [name, samples] : {std::pair{"arm1", &arm1_samples}, std::pair{"coordinator", &coordinator_samples}}) {
    const Figures f = flatness(*samples, 15.0);
    std::printf("soak %s (seed %u, %d restarts, %.0f s): RSS %ld -> %ld KiB (max %ld), fds %ld -> %ld (%ld..%ld), "
                "threads %ld -> %ld (%ld..%ld)\n",
                name, seed, churns, duration, f.base.rss_kib, f.last.rss_kib, f.rss_max, f.base.fds, f.last.fds, f.fds_min,
                f.fds_max, f.base.threads, f.last.threads, f.threads_min, f.threads_max);
    ASSERT_GT(f.base.rss_kib, 0) << name;
    EXPECT_LE(f.last.rss_kib, f.base.rss_kib + f.base.rss_kib / 10) << name << ": RSS grew by more than 10 %";
    EXPECT_LE(f.fds_max - f.fds_min, 2) << name << ": file descriptors grew";
    EXPECT_LE(f.threads_max - f.threads_min, 2) << name << ": threads grew";
  }
}

}  // namespace
}  // namespace robosync::testing
