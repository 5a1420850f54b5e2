#pragma once

// Swarms in docker containers for the fault tests: a compose project written by `robosync compose`,
// brought up, faulted with docker's own commands, and always taken down (ComposeSwarm's
// destructor), also when a test fails half-way.

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "process_util.hpp"

namespace robosync::testing {

inline const std::string kImage = "robosync:latest";

/// Why docker tests cannot run here, or empty when they can.
inline std::string docker_unavailable() {
  if (run_command("command -v docker").exit_code != 0) return "docker is not installed";
  const auto info = run_command("docker info --format '{{.ServerVersion}}'");
  if (info.exit_code != 0) return "no Docker Engine answers (" + info.output.substr(0, 200) + ")";
  if (run_command("command -v docker-compose || docker compose version").exit_code != 0) {
    return "neither docker-compose nor the docker compose plugin is installed";
  }
  return "";
}

/// The compose command line: docker-compose (Debian's) or the docker compose plugin.
inline std::string compose_command() {
  static const std::string cmd = run_command("command -v docker-compose").exit_code == 0 ? "docker-compose" : "docker compose";
  return cmd;
}

/// Projects of test processes that are gone (a test run killed by its time-out) leave containers and
/// networks behind that would hold the test subnets: remove them.
inline void remove_stale_test_projects() {
  const auto nets = run_command("docker network ls --format '{{.Name}}' --filter name=rsdt-");
  std::stringstream lines(nets.output);
  for (std::string net; std::getline(lines, net);) {
    // rsdt-<pid>-<test>-net
    const auto dash = net.find('-', 5);
    if (net.rfind("rsdt-", 0) != 0 || dash == std::string::npos) continue;
    const std::string pid = net.substr(5, dash - 5);
    if (pid.empty() || fs::exists("/proc/" + pid)) continue;
    const std::string project = net.substr(0, net.size() - 4);
    run_command("docker ps -aq --filter label=com.docker.compose.project=" + project + " | xargs -r docker rm -f");
    run_command("docker network rm " + net);
  }
}

/// A swarm file for containers: config/docker-three-arms.yaml under a unique name, on `domain`,
/// lasting `duration` s.
inline fs::path docker_swarm(const fs::path& dir, const std::string& name, int domain, double duration) {
  std::string text = slurp(fs::path(ROBOSYNC_SOURCE_DIR) / "config/docker-three-arms.yaml");
  text.replace(text.find("name: docker-three-arms"), 23, "name: " + unique_name(name));
  text.replace(text.find("duration: 10.0"), 14, "duration: " + std::to_string(duration));
  text.replace(text.find("domain: 160"), 11, "domain: " + std::to_string(domain));
  const fs::path f = dir / (name + ".yaml");
  std::ofstream(f) << text;
  return f;
}

class ComposeSwarm {
 public:
  /// Writes the project (robosync compose) into dir/run on a subnet of its own (10.213.<domain>.0/24).
  ComposeSwarm(const fs::path& swarm_file, const fs::path& dir, const std::string& test, int domain)
      : run_(dir / "run"), project_("rsdt-" + std::to_string(::getpid()) + "-" + test) {
    remove_stale_test_projects();
    subnet_prefix_ = "10.213." + std::to_string(domain) + ".";
    const auto r = run_command(std::string(ROBOSYNC_BIN) + " compose " + swarm_file.string() + " --out " + run_.string() +
                               " --project " + project_ + " --subnet " + subnet_prefix_ + "0/24");
    generated_ = r.exit_code == 0;
    EXPECT_TRUE(generated_) << r.output;
  }
  ComposeSwarm(const ComposeSwarm&) = delete;
  ComposeSwarm& operator=(const ComposeSwarm&) = delete;
  ~ComposeSwarm() { down(); }

  [[nodiscard]] const fs::path& run() const { return run_; }
  [[nodiscard]] const std::string& project() const { return project_; }
  [[nodiscard]] std::string network() const { return project_ + "-net"; }
  [[nodiscard]] std::string container(const std::string& service) const { return project_ + "-" + service; }
  /// Container addresses: coordinator .2, then the robots in file order from .3.
  [[nodiscard]] std::string address(int host) const { return subnet_prefix_ + std::to_string(2 + host); }

  [[nodiscard]] std::string compose(const std::string& args) const {
    return compose_command() + " -p " + project_ + " -f " + (run_ / "compose.yaml").string() + " " + args;
  }

  bool up() {
    if (!generated_) return false;
    up_ = true;
    const auto r = run_command(compose("up -d --no-color"));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return r.exit_code == 0;
  }

  /// Up, and `seconds` into the run (the coordinator announced the start): where a fault goes.
  bool run_for(double seconds) {
    if (!up()) return false;
    const bool started = wait_for_log("coordinator", "starts in", 90);
    EXPECT_TRUE(started) << logs("coordinator");
    if (started) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    return started;
  }

  /// Waits for every container to end, keeps their logs next to the results; true when all exited 0.
  bool finish(const std::vector<std::string>& services, double timeout_s = 120) const {
    const auto codes = wait_all(services, timeout_s);
    save_logs(services);
    const bool ok = codes == std::vector<int>(services.size(), 0);
    if (!ok) {
      // Which container, with what status, and its own log: a failure names its process.
      std::string why = codes.empty() ? "not every container exited within " + std::to_string(timeout_s) + " s\n" : "";
      bool coordinator_shown = false;
      for (std::size_t i = 0; i < services.size(); ++i) {
        const bool bad = i >= codes.size() || codes[i] != 0;
        coordinator_shown = coordinator_shown || (bad && services[i] == "coordinator");
        why += services[i] + ": " + (i < codes.size() ? "exit status " + std::to_string(codes[i]) : "still running") + "\n";
        if (bad) {
          why += run_command("docker inspect -f 'OOM-killed: {{.State.OOMKilled}}, error: \"{{.State.Error}}\"' " + container(services[i])).output;
          why += "--- " + services[i] + "'s log\n" + logs(services[i]) + "\n";
        }
      }
      ADD_FAILURE() << why << (coordinator_shown ? "" : "--- the coordinator's log\n" + logs("coordinator"));
    }
    return ok;
  }

  /// `docker logs` of a service, as text.
  [[nodiscard]] std::string logs(const std::string& service) const {
    return run_command("docker logs " + container(service)).output;
  }

  bool wait_for_log(const std::string& service, const std::string& text, double timeout_s) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      if (logs(service).find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return false;
  }

  /// Waits until every container has exited; their exit codes (coordinator first), empty on time-out.
  std::vector<int> wait_all(const std::vector<std::string>& services, double timeout_s) const {
    std::string cmd = "timeout " + std::to_string(static_cast<int>(timeout_s)) + " docker wait";
    for (const auto& s : services) cmd += " " + container(s);
    const auto r = run_command(cmd);
    std::vector<int> codes;
    if (r.exit_code != 0) return codes;
    std::stringstream in(r.output);
    for (int c = 0; in >> c;) codes.push_back(c);
    return codes;
  }

  /// Keeps every container's log next to the results (what `robosync compose --run` does).
  void save_logs(const std::vector<std::string>& services) const {
    for (const auto& s : services) std::ofstream(run_ / (s + ".log")) << logs(s);
  }

  void down() {
    if (!up_) return;
    up_ = false;
    run_command(compose("down --remove-orphans --timeout 2"));
    // Whatever compose could not remove (a container re-created by hand, a network it lost track of).
    run_command("docker ps -aq --filter label=com.docker.compose.project=" + project_ + " | xargs -r docker rm -f");
    run_command("docker network rm " + network() + " 2>/dev/null");
  }

 private:
  fs::path run_;
  std::string project_;
  std::string subnet_prefix_;
  bool generated_ = false;
  bool up_ = false;
};

}  // namespace robosync::testing
