#pragma once

// Starting, stopping and reading the output of real robosync processes in tests.

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace robosync::testing {

namespace fs = std::filesystem;

inline std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// Swarm time as a robosync process reads it on a host with no clock injection: the wall clock
/// (docs/hosts.md). What a hand-made peer must stamp its samples and statuses with.
inline std::int64_t swarm_time_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// A child process with its output in a log file. Killed (SIGKILL) when destroyed if still running,
/// so a failing test never leaves processes behind.
class Process {
 public:
  Process(const std::string& exe, const std::vector<std::string>& args, const fs::path& log) : log_(log) {
    std::vector<std::string> argv_s{exe};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  ~Process() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  [[nodiscard]] pid_t pid() const { return pid_; }
  [[nodiscard]] bool running() {
    if (done_) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      done_ = true;
      status_ = st;
    }
    return !done_;
  }
  void kill(int sig) { ::kill(pid_, sig); }
  /// Waits up to timeout_s; returns the exit code (-signal when killed, -1000 on time-out: then killed).
  int wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (running()) {
      if (std::chrono::steady_clock::now() > end) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
        done_ = true;
        return -1000;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -WTERMSIG(status_);
  }
  [[nodiscard]] std::string output() const {
    std::ifstream in(log_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  /// Polls the log until it contains `text`; false after timeout_s.
  bool wait_for_output(const std::string& text, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      if (output().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

 private:
  fs::path log_;
  pid_t pid_ = -1;
  bool done_ = false;
  int status_ = 0;
};

/// Runs a shell command to its end: exit code (-1 when it did not exit) and stdout + stderr.
struct CommandResult {
  int exit_code = -1;
  std::string output;
};
inline CommandResult run_command(const std::string& cmd) {
  CommandResult r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) r.output += buf;
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// A tmpfs of `size` ("1m") mounted at `at` for as long as the object lives: a disk that fills up.
/// Needs root; mounted() says whether it worked, error() why not.
class SmallDisk {
 public:
  SmallDisk(const fs::path& at, const std::string& size, const std::string& name) : at_(at) {
    fs::create_directories(at);
    const auto r = run_command("mount -t tmpfs -o size=" + size + " " + name + " " + at.string());
    mounted_ = r.exit_code == 0;
    error_ = r.output;
  }
  ~SmallDisk() {
    if (mounted_) (void)run_command("umount -l " + at_.string());
  }
  SmallDisk(const SmallDisk&) = delete;
  SmallDisk& operator=(const SmallDisk&) = delete;
  [[nodiscard]] bool mounted() const { return mounted_; }
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  fs::path at_;
  bool mounted_ = false;
  std::string error_;
};

inline nlohmann::json read_json(const fs::path& f) {
  std::ifstream in(f);
  return nlohmann::json::parse(in);
}

inline std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Inserts `text` into swarm file `file` right after the first `anchor` (a line of it, with its
/// newline): a key the test needs where the shared test swarm has none.
inline void insert_after(const fs::path& file, const std::string& anchor, const std::string& text) {
  std::string s = slurp(file);
  const auto at = s.find(anchor);
  ASSERT_NE(at, std::string::npos) << anchor << " not in " << file;
  s.insert(at + anchor.size(), text);
  std::ofstream(file) << s;
}

inline fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("robosync-proc-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// The value of column `col` in the last row of a robosync state CSV.
inline double last_value(const fs::path& csv, const std::string& col) {
  std::ifstream in(csv);
  std::string header, line, last;
  std::getline(in, header);
  while (std::getline(in, line)) last = line;
  std::vector<std::string> names, cells;
  std::stringstream hs(header), ls(last);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
  for (std::size_t i = 0; i < names.size() && i < cells.size(); ++i) {
    if (names[i] == col) return std::stod(cells[i]);
  }
  return std::nan("");
}

/// The maximum of column `col` over rows with t in [from, to).
inline double max_value(const fs::path& csv, const std::string& col, double from, double to) {
  std::ifstream in(csv);
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> names;
  std::stringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  const auto idx = static_cast<std::size_t>(std::find(names.begin(), names.end(), col) - names.begin());
  double m = 0.0;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) v.push_back(std::stod(c));
    if (v.size() > idx && v[0] >= from && v[0] < to) m = std::max(m, v[idx]);
  }
  return m;
}

/// For each row of `a` with t in [from, to), max_j |q_j(a) − q_j(b)|, b interpolated linearly at
/// a's instants (agents log when they actually sampled): the true synchronization error between
/// two robots from their own logs, at the instants both logged.
inline std::vector<double> q_differences(const fs::path& a, const fs::path& b, int joints, double from, double to) {
  auto read = [&](const fs::path& f) {
    std::vector<std::vector<double>> rows;
    std::ifstream in(f);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::stringstream ls(line);
      for (std::string c; std::getline(ls, c, ',');) v.push_back(std::stod(c));
      if (v.size() > static_cast<std::size_t>(joints)) rows.push_back(std::move(v));
    }
    return rows;
  };
  const auto ra = read(a), rb = read(b);
  std::vector<double> out;
  std::size_t k = 1;
  for (const auto& va : ra) {
    const double t = va[0];
    if (t < from || t >= to) continue;
    while (k < rb.size() && rb[k][0] < t) ++k;
    if (k >= rb.size() || rb[k - 1][0] > t) continue;
    const auto& lo = rb[k - 1];
    const auto& hi = rb[k];
    const double w = hi[0] > lo[0] ? (t - lo[0]) / (hi[0] - lo[0]) : 0.0;
    double worst = 0.0;
    for (int j = 1; j <= joints; ++j) {
      const auto c = static_cast<std::size_t>(j);
      worst = std::max(worst, std::abs(va[c] - ((1.0 - w) * lo[c] + w * hi[c])));
    }
    out.push_back(worst);
  }
  return out;
}

/// The maximum of q_differences; NaN when the logs share no instant.
inline double max_q_difference(const fs::path& a, const fs::path& b, int joints, double from, double to) {
  const auto d = q_differences(a, b, joints, from, to);
  return d.empty() ? std::nan("") : *std::max_element(d.begin(), d.end());
}

inline std::size_t data_rows(const fs::path& csv) {
  std::ifstream in(csv);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n > 0 ? n - 1 : 0;
}

#ifdef ROBOSYNC_SOURCE_DIR
/// The three-arm demo swarm, shortened, at 500 Hz (these tests are about faults, not rate: half
/// the CPU keeps them meaningful on a loaded 2-core machine) and on its own domain.
inline constexpr double kTestPeriod = 0.002;

/// The swarm name (the DDS partition) carries the test process's pid, so two test runs on one
/// machine (two checkouts, a developer and CI) never hear each other's agents.
inline std::string unique_name(const std::string& name) { return name + "-" + std::to_string(::getpid()); }

/// A copy of a shipped swarm file under a unique swarm name.
inline fs::path unique_copy(const fs::path& config, const fs::path& dir) {
  std::string text = "\n" + slurp(config);  // so a `name:` on the first line is found too
  const auto at = text.find("\nname: ") + 7;
  const auto end = text.find('\n', at);
  const std::string name = text.substr(at, end - at);
  text.replace(at, end - at, unique_name(name));
  const fs::path f = dir / config.filename();
  std::ofstream(f) << text.substr(1);
  return f;
}

/// `dds_extra`: more keys of the dds mapping ("discovery: {mode: server}").
inline fs::path test_swarm(const fs::path& dir, const std::string& name, int domain, double duration, double lease = 0.2,
                           const std::string& dds_extra = "") {
  std::string text = slurp(fs::path(ROBOSYNC_SOURCE_DIR) / "config/three-arms-pdplus.yaml");
  text.replace(text.find("control_period: 0.001"), 21, "control_period: 0.002");
  text.replace(text.find("name: three-arms-pdplus"), 23, "name: " + unique_name(name));
  text.replace(text.find("duration: 10.0"), 14, "duration: " + std::to_string(duration));
  text += "\ndds: {domain: " + std::to_string(domain) + ", lease: " + std::to_string(lease) +
          (dds_extra.empty() ? "" : ", " + dds_extra) + "}\n";
  text += "runtime: {ready_timeout: 30, start_delay: 0.3}\n";
  const fs::path f = dir / (name + ".yaml");
  std::ofstream(f) << text;
  return f;
}

#endif  // ROBOSYNC_SOURCE_DIR

#ifdef ROBOSYNC_AGENT_BIN
/// Hosts booted at different times, on one machine: time namespaces (unshare --time).

/// The seconds this host has been up (a time namespace's monotonic clock cannot go below 0).
inline double uptime_s() {
  std::ifstream in("/proc/uptime");
  double up = 0.0;
  in >> up;
  return up;
}

/// Whether this process may make time namespaces (root or CAP_SYS_ADMIN, a kernel with them).
inline bool time_namespaces_work() {
  return run_command("unshare --time --fork --monotonic 5 true").exit_code == 0;
}

/// robosync-agent in a time namespace whose CLOCK_MONOTONIC reads `monotonic_offset_s` more than
/// this host's; the agent dies with the unshare process.
inline std::unique_ptr<Process> agent_on_a_host_booted_apart(const fs::path& file, const fs::path& out, const std::string& robot,
                                                            int monotonic_offset_s) {
  return std::make_unique<Process>(
      "/usr/bin/unshare",
      std::vector<std::string>{"--time", "--fork", "--kill-child", "--monotonic", std::to_string(monotonic_offset_s),
                               ROBOSYNC_AGENT_BIN, "--swarm", file.string(), "--robot", robot, "--out", out.string()},
      out / (robot + ".log"));
}

#endif  // ROBOSYNC_AGENT_BIN

}  // namespace robosync::testing
