// `robosync compose`'s files and `compose --run`: the swarm brought up as docker-compose
// services, waited for, its logs kept, taken down and summarized as `robosync launch` does.
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "robosync/deploy/compose.hpp"
#include "robosync/deploy/spawn.hpp"
#include "robosync/swarm/run_summary.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::deploy {

using namespace swarm;

namespace {

namespace fs = std::filesystem;

/// The robosync image's user (docker/Dockerfile: useradd --uid 10001): the owner a root caller
/// gives the results folder, so the containers can write into it.
constexpr uid_t kImageUid = 10001;

volatile sig_atomic_t g_interrupted = 0;
void on_signal(int) { g_interrupted = 1; }

/// docker-compose (Debian's, v1) or the `docker compose` plugin (v2): the same file works with both.
struct ComposeTool {
  fs::path exe;
  std::vector<std::string> prefix;
};

ComposeTool compose_tool() {
  if (const auto v1 = find_on_path("docker-compose")) return {*v1, {}};
  if (const auto docker = find_on_path("docker")) {
    if (const pid_t pid = spawn(*docker, {"compose", "version"}, fs::path("/dev/null")); pid > 0) {
      int status = 0;
      ::waitpid(pid, &status, 0);
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {*docker, {"compose"}};
    }
  }
  throw std::runtime_error("compose --run: neither docker-compose nor `docker compose` is installed");
}

/// Runs a tool to its end (or kills it after timeout_s); its output goes to `log`. The exit status.
int run_tool(const fs::path& exe, const std::vector<std::string>& args, const fs::path& log, double timeout_s = 120.0) {
  const pid_t pid = spawn(exe, args, log);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string tail_of(const fs::path& log, std::size_t lines = 15) {
  std::ifstream in(log);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) out += "\n  " + all[i];
  return out;
}

/// The project's containers and network come down however the run ends (an exception, Ctrl-C).
class ProjectGuard {
 public:
  ProjectGuard(ComposeTool tool, std::vector<std::string> project_args, fs::path log)
      : tool_(std::move(tool)), project_args_(std::move(project_args)), log_(std::move(log)) {}
  ProjectGuard(const ProjectGuard&) = delete;
  ProjectGuard& operator=(const ProjectGuard&) = delete;
  ~ProjectGuard() { down(); }
  void down() {
    if (done_) return;
    done_ = true;
    auto args = tool_.prefix;
    args.insert(args.end(), project_args_.begin(), project_args_.end());
    args.insert(args.end(), {"down", "--remove-orphans", "--timeout", "5"});
    if (run_tool(tool_.exe, args, log_) != 0) spdlog::warn("compose: `down` failed: {}", tail_of(log_));
  }

 private:
  ComposeTool tool_;
  std::vector<std::string> project_args_;
  fs::path log_;
  bool done_ = false;
};

int run_swarm(const ComposeRunOptions& a, const SwarmSpec& spec, const ComposePlan& plan, const fs::path& out) {
  const auto tool = compose_tool();
  const auto docker = find_on_path("docker");
  if (!docker) throw std::runtime_error("compose --run: docker is not installed");
  const std::vector<std::string> project{"-p", plan.project, "-f", (out / "compose.yaml").string()};
  auto with = [&](std::vector<std::string> args) {
    auto all = tool.prefix;
    all.insert(all.end(), project.begin(), project.end());
    all.insert(all.end(), args.begin(), args.end());
    return all;
  };

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  ProjectGuard guard(tool, project, out / "compose-down.log");
  const auto up_started = std::chrono::steady_clock::now();
  if (run_tool(tool.exe, with({"up", "-d", "--force-recreate", "--no-color"}), out / "compose-up.log") != 0) {
    throw std::runtime_error("compose: `up` failed (is the image " + a.options.image +
                             " built? docker/build-images.sh):" + tail_of(out / "compose-up.log"));
  }
  spdlog::info("compose: {} containers up in {:.1f} s (project {}, network {} {})", plan.hosts.size(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - up_started).count(), plan.project,
               plan.network, plan.subnet);

  // `docker wait` prints each container's exit status once all have exited.
  std::vector<std::string> wait_args{"wait"};
  for (const auto& h : plan.hosts) wait_args.push_back(h.container);
  const fs::path wait_log = out / "compose-wait.log";
  const pid_t waiter = spawn(*docker, wait_args, wait_log);
  const double timeout = a.timeout_s > 0.0 ? a.timeout_s
                                           : spec.runtime.ready_timeout_s + spec.runtime.start_delay_s + spec.duration_s + 60.0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  int status = 0;
  bool timed_out = false;
  while (::waitpid(waiter, &status, WNOHANG) != waiter) {
    if (g_interrupted || std::chrono::steady_clock::now() > deadline) {
      timed_out = !g_interrupted;
      if (timed_out) spdlog::error("compose: the run did not end within {:.0f} s: stopping it", timeout);
      if (g_interrupted) spdlog::warn("compose: interrupted: stopping every container");
      run_tool(tool.exe, with({"stop", "--timeout", "5"}), out / "compose-stop.log");
      ::waitpid(waiter, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::vector<int> exit_codes;
  {
    std::ifstream in(wait_log);
    for (int code = 0; in >> code;) exit_codes.push_back(code);
  }
  for (const auto& h : plan.hosts) {
    run_tool(*docker, {"logs", h.container}, out / (h.service + ".log"));
  }
  guard.down();
  if (g_interrupted) return 130;
  if (timed_out) return 1;
  if (exit_codes.size() != plan.hosts.size()) {
    throw std::runtime_error("compose: `docker wait` gave no exit status for every container:" + tail_of(wait_log));
  }
  bool ok = true;
  for (std::size_t i = 0; i < plan.hosts.size(); ++i) {
    if (exit_codes[i] != 0) {
      spdlog::error("compose: {} exited with status {}; see {}", plan.hosts[i].container, exit_codes[i],
                    (out / (plan.hosts[i].service + ".log")).string());
      ok = false;
    }
  }
  if (!ok) return 1;

  RunSummaryOptions summary_options;
  summary_options.mode = "compose";
  summary_options.plots = !a.no_plots;
  for (std::size_t i = 0; i < plan.hosts.size(); ++i) {
    const auto& h = plan.hosts[i];
    if (!h.robot.empty()) summary_options.per_robot[h.robot] = {{"container", h.container}, {"address", h.address}, {"exit_code", exit_codes[i]}};
  }
  log_run_summary(spec, write_run_summary(spec, out, summary_options), "compose");
  return 0;
}

/// The engine's cgroup driver ("cgroupfs", "systemd"), or empty when no engine answers.
std::string cgroup_driver() {
  const auto docker = find_on_path("docker");
  if (!docker) return "";
  const fs::path tmp = fs::temp_directory_path() / ("robosync-cgroup-driver-" + std::to_string(::getpid()));
  std::string driver;
  if (run_tool(*docker, {"info", "--format", "{{.CgroupDriver}}"}, tmp, 20.0) == 0) std::ifstream(tmp) >> driver;
  fs::remove(tmp);
  return driver;
}

}  // namespace

ComposeResult compose(const ComposeRunOptions& a) {
  const SwarmSpec source = load_swarm_file(a.file);
  auto options = a.options;
  if (a.cgroup_parent == "auto") {
    // cgroupfs: /docker holds every container under one weight; give each its own (docs/docker.md).
    options.cgroup_parent_prefix = cgroup_driver() == "cgroupfs" ? "/robosync-host" : "";
  } else if (a.cgroup_parent != "none") {
    options.cgroup_parent_prefix = a.cgroup_parent;
  }
  const fs::path out = fs::absolute(a.out);
  fs::create_directories(out);
  // The containers write as the caller (their files are the caller's), or as the image's user
  // when the caller is root (robosync runs as no root in its containers).
  if (::geteuid() != 0) {
    options.user = std::to_string(::geteuid()) + ":" + std::to_string(::getegid());
  } else if (::chown(out.c_str(), kImageUid, kImageUid) != 0) {
    throw std::runtime_error("compose: cannot hand " + out.string() + " to the image's user " + std::to_string(kImageUid));
  }
  const ComposePlan plan = plan_compose(source, options);
  // A new run: files of an earlier one must not be merged into this one's summary.
  for (const auto& h : plan.hosts) {
    fs::remove(out / (h.service + ".csv"));
    fs::remove(out / (h.service + ".json"));
    fs::remove(out / (h.service + ".log"));
  }
  for (const char* f : {"coordinator.json", "summary.json", "errors.png"}) fs::remove(out / f);

  if (source.dds.secured()) {
    // The containers see DIR only: the credentials go there, readable by the containers' user
    // (keys are 0600). Copied afresh, so a re-run of `security init` is picked up.
    const fs::path creds = out / "security";
    fs::remove_all(creds);
    fs::copy(source.dds.security_dir, creds, fs::copy_options::recursive);
    if (::geteuid() == 0) {
      for (const auto& e : fs::recursive_directory_iterator(creds)) {
        if (::chown(e.path().c_str(), kImageUid, kImageUid) != 0) {
          throw std::runtime_error("compose: cannot hand " + e.path().string() + " to the image's user");
        }
      }
      if (::chown(creds.c_str(), kImageUid, kImageUid) != 0) throw std::runtime_error("compose: cannot hand " + creds.string() + " to the image's user");
    }
    spdlog::info("compose: DDS Security on: credentials from {} copied to {}", source.dds.security_dir.string(), creds.string());
  }
  const fs::path swarm_file = out / "swarm.yaml";
  std::ofstream(swarm_file) << container_swarm_yaml(a.file, plan, options);
  const SwarmSpec spec = load_swarm_file(swarm_file);  // what every container will load
  std::ofstream(out / "compose.yaml") << compose_yaml(source, plan, options, out);

  spdlog::info("compose: swarm '{}': project {}, network {} ({}), DDS domain {} over UDP with unicast discovery", spec.name,
               plan.project, plan.network, plan.subnet, plan.domain);
  if (!options.cgroup_parent_prefix.empty()) spdlog::info("compose: container k in cgroup {}<k>", options.cgroup_parent_prefix);
  for (const auto& h : plan.hosts) spdlog::info("compose: {:>24} at {}", h.container, h.address);
  if (!a.run) return {0, plan, out};
  return {run_swarm(a, spec, plan, out), plan, out};
}


}  // namespace robosync::deploy
