// robosync launch: the coordinator and one agent process per robot on this machine, supervised;
// their per-robot outputs merged into the same files `robosync sim` writes.
#include "robosync/deploy/launch.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netdb.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "robosync/deploy/discovery_servers.hpp"
#include "robosync/agent/realtime.hpp"
#include "robosync/deploy/spawn.hpp"
#include "robosync/swarm/log_writer.hpp"
#include "robosync/swarm/run_summary.hpp"
#include "robosync/swarm/security.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::deploy {

using namespace swarm;

namespace {

namespace fs = std::filesystem;

volatile sig_atomic_t g_interrupted = 0;
void on_sigint(int) { g_interrupted = 1; }

/// An agent, the coordinator, or a robot process (robosync-robot: a simulated driver).
enum class Kind { Agent, Coordinator, Robot };

struct Child {
  std::string name;  // robot id or "coordinator"
  pid_t pid = -1;
  bool running = false;
  int status = 0;
  std::vector<std::string> args;      // an agent's, to start it again
  nlohmann::json restarts = nlohmann::json::array();
  Kind kind = Kind::Agent;
  nlohmann::json death = nullptr;  // a robot process that died during the run: how and when
};

/// How launch supervises: where the agents' files are, and whether a dead agent is started again.
struct Supervision {
  fs::path out;
  fs::path agent_exe;
  double timeout_s = 0.0;
  bool restart_on_failure = false;
  int max_restarts = 0;
  transport::TimeNs started = 0;  // steady clock
};

/// Removes `<id>.<n>.*` (keep_incarnation's files) from `out`.
void remove_incarnations(const fs::path& out, const std::string& id) {
  std::error_code ec;
  std::vector<fs::path> old;
  for (auto it = fs::directory_iterator(out, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(id + ".", 0) != 0) continue;
    const std::string rest = name.substr(id.size() + 1);
    const auto dot = rest.find('.');
    if (dot == 0 || dot == std::string::npos || rest.find_first_not_of("0123456789") != dot) continue;
    old.push_back(it->path());
  }
  for (const auto& f : old) fs::remove(f, ec);
}

/// Moves a dead agent's files out of the way of its next incarnation: `<id>.<n>.csv|json|log|rec`,
/// the n-th incarnation's (the first is 1).
void keep_incarnation(const fs::path& out, const std::string& id, int n) {
  for (const char* ext : {".csv", ".json", ".log", ".rec"}) {
    std::error_code ec;
    const fs::path from = out / (id + ext);
    if (fs::exists(from, ec)) fs::rename(from, out / (id + "." + std::to_string(n) + ext), ec);
  }
}

fs::path own_dir() { return own_exe().parent_path(); }

/// The IPv4 addresses of this machine's interfaces (what `robots[i].host` is compared with).
std::vector<std::string> local_ipv4_addresses() {
  std::vector<std::string> out;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return out;
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(a->ifa_addr)->sin_addr, text, sizeof text);
    out.emplace_back(text);
  }
  ::freeifaddrs(list);
  return out;
}

/// Whether `host` (an address or a name) is one of `local`'s; a name that does not resolve is not.
bool is_local(const std::string& host, const std::vector<std::string>& local) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (::getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0 || found == nullptr) return false;
  bool yes = false;
  for (const addrinfo* f = found; f != nullptr && !yes; f = f->ai_next) {
    char text[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(f->ai_addr)->sin_addr, text, sizeof text);
    yes = std::find(local.begin(), local.end(), text) != local.end();
  }
  ::freeaddrinfo(found);
  return yes;
}

void signal_all(std::vector<Child>& children, int sig) {
  for (auto& c : children) {
    if (c.running) ::kill(c.pid, sig);
  }
}

/// SIGTERM to the robot processes still running (each writes its <id>.robot.json), SIGKILL to
/// any still there after 3 s.
void stop_robot_processes(std::vector<Child>& children) {
  for (auto& c : children) {
    if (c.kind == Kind::Robot && c.running) ::kill(c.pid, SIGTERM);
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  for (auto& c : children) {
    if (c.kind != Kind::Robot || !c.running) continue;
    while (c.running && std::chrono::steady_clock::now() < until) {
      if (::waitpid(c.pid, &c.status, WNOHANG) == c.pid) c.running = false;
      if (c.running) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (c.running) {
      spdlog::warn("launch: {}'s robot process (pid {}) did not stop within 3 s of SIGTERM: killed", c.name, c.pid);
      ::kill(c.pid, SIGKILL);
      ::waitpid(c.pid, &c.status, 0);
      c.running = false;
    }
  }
}

/// Waits for every child, forwarding Ctrl-C; with `restart: on-failure`, starts a dead agent
/// again while the run goes on. Returns false when one failed (already reported).
bool supervise(std::vector<Child>& children, const Supervision& sv) {
  // Robot processes are drivers: they run until told to stop, once the agents are done.
  auto run_goes = [](const Child& c) { return c.running && c.kind != Kind::Robot; };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(sv.timeout_s);
  bool forwarded = false;
  bool ok = true;
  auto coordinator_running = [&] {
    return std::any_of(children.begin(), children.end(), [](const Child& c) { return c.name == "coordinator" && c.running; });
  };
  const bool coordinator_here =
      std::any_of(children.begin(), children.end(), [](const Child& c) { return c.name == "coordinator"; });
  while (std::any_of(children.begin(), children.end(), run_goes)) {
    if (g_interrupted && !forwarded) {
      spdlog::warn("launch: interrupted: stopping every process");
      signal_all(children, SIGINT);
      forwarded = true;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      spdlog::error("launch: the run did not end within {:.0f} s: terminating it", sv.timeout_s);
      signal_all(children, SIGTERM);
      std::this_thread::sleep_for(std::chrono::seconds(2));
      signal_all(children, SIGKILL);
      ok = false;
    }
    for (auto& c : children) {
      if (!c.running) continue;
      int status = 0;
      if (::waitpid(c.pid, &status, WNOHANG) != c.pid) continue;
      c.running = false;
      c.status = status;
      const bool clean = WIFEXITED(status) && (WEXITSTATUS(status) == 0 || (forwarded && WEXITSTATUS(status) == 130));
      if (clean || !ok) continue;
      if (c.kind == Kind::Robot) {
        // A dead driver is the arm's fault, not the swarm's: its agent trips its safe stop
        // (measurement_stale) and stops publishing, the others drop it and go on.
        const fs::path log = sv.out / (c.name + ".robot.log");
        const std::string message = death_message(log);
        const double at = transport::to_seconds(agent::steady_now() - sv.started);
        c.death = {{"at_s", at}, {"cause", describe_exit(status)}, {"message", message}};
        spdlog::error("launch: {}'s robot process (pid {}) {}{}; its agent trips its safe stop and the swarm goes on "
                      "without it; see {}",
                      c.name, c.pid, describe_exit(status), message.empty() ? "" : ": " + message, log.string());
        continue;
      }
      const bool agent = c.kind == Kind::Agent;
      const fs::path log = agent ? sv.out / (c.name + ".log") : fs::path();
      const std::string message = agent ? death_message(log) : "";
      const std::string why = describe_exit(status) + (message.empty() ? "" : ": " + message);
      // A run still going (its coordinator here alive, or elsewhere) is worth rejoining.
      const bool run_goes_on = !forwarded && (!coordinator_here || coordinator_running());
      if (agent && sv.restart_on_failure && run_goes_on && static_cast<int>(c.restarts.size()) < sv.max_restarts) {
        const int n = static_cast<int>(c.restarts.size()) + 1;
        keep_incarnation(sv.out, c.name, n);
        const pid_t dead = c.pid;
        c.pid = spawn(sv.agent_exe, c.args, log);
        c.running = true;
        const double at = transport::to_seconds(agent::steady_now() - sv.started);
        c.restarts.push_back({{"at_s", at}, {"cause", describe_exit(status)}, {"message", message}, {"pid", dead},
                              {"new_pid", c.pid}, {"files", c.name + "." + std::to_string(n) + ".*"}});
        spdlog::warn("launch: {} (pid {}) {}; restarting it (restart: on-failure, {} of {}) as pid {}; the dead "
                     "incarnation's files are {}.{}.*",
                     c.name, dead, why, n, sv.max_restarts, c.pid, (sv.out / c.name).string(), n);
        continue;
      }
      spdlog::error("launch: {} (pid {}) {}; see {}{}", c.name, c.pid, why, agent ? log.string() : std::string("the output above"),
                    agent && sv.restart_on_failure && run_goes_on ? fmt::format(" (restarted {} times already: max_restarts)", c.restarts.size())
                    : agent && !sv.restart_on_failure ? std::string(" (runtime: {restart: on-failure} would start it again)")
                                                      : std::string());
      ok = false;
      signal_all(children, SIGTERM);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  stop_robot_processes(children);
  return ok && !g_interrupted;
}

}  // namespace

LaunchSet launch_set(const SwarmSpec& spec, const LaunchOptions& a) {
  LaunchSet set;
  if (a.robots.empty() && spec.on_hosts()) {
    // The file places every process on a host: start the ones placed on this one.
    const auto local = local_ipv4_addresses();
    for (const auto& r : spec.robots) {
      if (is_local(r.host, local)) set.robots.push_back(r.id);
    }
    set.coordinator = a.coordinator.value_or(is_local(spec.coordinator_host, local));
    if (set.robots.empty() && !set.coordinator) {
      throw std::invalid_argument(fmt::format(
          "launch: {} places no process on this host (its addresses: {}): run it on the hosts the file names, or give --robots",
          spec.source.string(), fmt::join(local, ", ")));
    }
  } else if (a.robots.empty()) {
    for (const auto& r : spec.robots) set.robots.push_back(r.id);
    set.coordinator = a.coordinator.value_or(true);
  } else {
    if (!a.coordinator) {
      throw std::invalid_argument("launch: with --robots, say whether this host runs the coordinator: --coordinator on "
                                  "exactly one host, --no-coordinator on the others");
    }
    for (const auto& id : a.robots) {
      if (spec.index_of(id) < 0) throw std::invalid_argument("launch: --robots: no robot '" + id + "' in " + spec.source.string());
      if (std::find(set.robots.begin(), set.robots.end(), id) != set.robots.end()) {
        throw std::invalid_argument("launch: --robots names '" + id + "' twice");
      }
      set.robots.push_back(id);
    }
    set.coordinator = *a.coordinator;
  }
  set.whole_swarm = set.coordinator && set.robots.size() == spec.robots.size();
  return set;
}

LaunchResult launch(const LaunchOptions& a) {
  SwarmSpec spec = load_swarm_file(a.file);
  const LaunchSet here = launch_set(spec, a);
  if (std::any_of(spec.robots.begin(), spec.robots.end(),
                  [](const RobotSpec& r) { return r.clock.offset_s != 0.0 || r.clock.drift_ppm != 0.0; })) {
    spdlog::warn("launch: the swarm file's clocks: is for robosync sim; these processes use their hosts' clocks (docs/hosts.md)");
  }
  if (a.domain) spec.dds.domain = *a.domain;
  if (a.middleware == std::string("cyclonedds") && spec.dds.discovery.mode == transport::DiscoveryMode::Server) {
    throw std::invalid_argument("launch: --middleware cyclonedds with dds.discovery mode server: Cyclone DDS cannot be a "
                                "client of a Fast DDS Discovery Server (use mode peers)");
  }
  if (spec.dds.secured()) {
    // Every process would refuse its credentials on its own, one log each: say it here, once.
    for (const auto& r : spec.robots) transport::check_security(security_files(spec, r.id));
    transport::check_security(security_files(spec, kCoordinatorParticipant));
    spdlog::info("launch: DDS Security on (credentials in {})", spec.dds.security_dir.string());
  }
  const fs::path out = fs::absolute(a.out);
  fs::create_directories(out);
  for (const auto& id : here.robots) {
    fs::remove(out / (id + ".csv"));
    fs::remove(out / (id + ".json"));
    fs::remove(out / (id + ".rec"));
    fs::remove(out / (id + ".robot.json"));
    remove_incarnations(out, id);  // an earlier run's restarted agents
  }
  if (here.coordinator) fs::remove(out / "coordinator.json");
  // The summary is written at the end: its space is taken now (docs/hardening.md, "A full disk").
  if (here.whole_swarm && !reserve_file(out / "summary.json", 64 * 1024 + 16 * 1024 * spec.robots.size())) {
    spdlog::warn("launch: cannot reserve space for {}: on a disk that fills up during the run it may not be written",
                 (out / "summary.json").string());
  }
  const fs::path bin = own_dir();
  const fs::path agent_exe = bin / "robosync-agent";
  const fs::path coordinator_exe = bin / "robosync-coordinator";
  for (const auto& exe : {agent_exe, coordinator_exe}) {
    if (!fs::exists(exe)) throw std::runtime_error("launch: " + exe.string() + " is missing (build it: it sits next to robosync)");
  }
  std::vector<std::string> common{"--swarm", fs::absolute(a.file).string(), "--domain", std::to_string(spec.dds.domain)};
  if (a.middleware) common.insert(common.end(), {"--middleware", *a.middleware});
  const transport::TimeNs launch_start = agent::steady_now();
  std::optional<DiscoveryServers> servers;
  // The servers run where the coordinator does: with a launch per host, one place.
  if (spec.dds.discovery.mode == transport::DiscoveryMode::Server && spec.dds.start_discovery_server && here.coordinator) {
    servers.emplace(spec.dds.discovery.servers, out);
    spdlog::info("launch: {} Fast DDS discovery server(s) running (logs in {})", spec.dds.discovery.servers.size(), out.string());
  }

  struct sigaction sa {};
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  std::vector<Child> children;
  // The robot processes first (plant.robot_process): an agent waits for its driver's first
  // JointState before it is ready.
  for (const auto& id : here.robots) {
    if (!spec.robots[static_cast<std::size_t>(spec.index_of(id))].plant.robot_process) continue;
    const fs::path robot_exe = bin / "robosync-robot";
    if (!fs::exists(robot_exe)) throw std::runtime_error("launch: " + robot_exe.string() + " is missing (build it: it sits next to robosync)");
    auto args = common;
    args.insert(args.end(), {"--robot", id, "--out", out.string()});
    children.push_back({id, spawn(robot_exe, args, out / (id + ".robot.log")), true, 0, args, nlohmann::json::array(), Kind::Robot});
  }
  for (const auto& id : here.robots) {
    auto args = common;
    args.insert(args.end(), {"--robot", id, "--out", out.string()});
    children.push_back({id, spawn(agent_exe, args, out / (id + ".log")), true, 0, args});
  }
  if (here.coordinator) {
    auto coordinator_args = common;
    coordinator_args.insert(coordinator_args.end(), {"--out", out.string()});
    children.push_back({"coordinator", spawn(coordinator_exe, coordinator_args, std::nullopt), true, 0, coordinator_args,
                        nlohmann::json::array(), Kind::Coordinator});
  }
  const auto drivers = std::count_if(children.begin(), children.end(), [](const Child& c) { return c.kind == Kind::Robot; });
  spdlog::info("launch: swarm '{}': {}{} of its {} agents{} started on DDS domain {} (logs in {})", spec.name,
               here.coordinator ? "coordinator and " : "", here.robots.size(), spec.robots.size(),
               drivers > 0 ? fmt::format(" and {} robot process(es)", drivers) : "", spec.dds.domain, out.string());

  Supervision sv;
  sv.out = out;
  sv.agent_exe = agent_exe;
  sv.timeout_s = spec.runtime.ready_timeout_s + spec.runtime.start_delay_s + spec.duration_s + 30.0;
  sv.restart_on_failure = spec.runtime.restart_on_failure;
  sv.max_restarts = spec.runtime.max_restarts;
  sv.started = launch_start;
  const bool ok = supervise(children, sv);
  for (const auto& c : children) {
    if (!c.restarts.empty()) {
      spdlog::warn("launch: {} was restarted {} time(s): {}", c.name, c.restarts.size(), c.restarts.back()["cause"].get<std::string>());
    }
  }
  if (servers && !servers->failed().empty()) spdlog::warn("launch: discovery server(s) ended during the run: {}", servers->failed());
  servers.reset();
  if (!ok) {
    fs::remove(reserve_path(out / "summary.json"));  // no summary comes
    spdlog::error("launch: the run failed{}", g_interrupted ? " (interrupted)" : "");
    return {g_interrupted ? 130 : 1, false};
  }
  if (!here.whole_swarm) {
    // The other hosts' robots (or the coordinator) ran elsewhere: their files are there.
    spdlog::info("launch: this host's part of the run is done; once every host's folder is collected: "
                 "robosync summarize {} <the other hosts' folders>",
                 out.string());
    return {0, false};
  }
  RunSummaryOptions summary_options;
  summary_options.mode = "launch";
  summary_options.plots = !a.no_plots;
  summary_options.started_at = launch_start;
  for (const auto& c : children) {
    if (c.kind != Kind::Robot) summary_options.per_robot[c.name] = {{"pid", c.pid}, {"restarts", c.restarts}};
  }
  for (const auto& c : children) {
    if (c.kind != Kind::Robot) continue;
    nlohmann::json rp = {{"pid", c.pid}, {"died", c.death}};
    // What the driver measured of itself (robot_main.cpp), when it could write it.
    std::ifstream in(out / (c.name + ".robot.json"));
    const auto own = nlohmann::json::parse(in, nullptr, false);
    if (!own.is_discarded()) {
      for (const char* k : {"steps", "overruns", "commands_received", "commands_superseded", "brake_engaged", "cpu_s", "cpu_per_wall"}) {
        if (own.contains(k)) rp[k] = own[k];
      }
    }
    summary_options.per_robot[c.name]["robot_process"] = rp;
  }
  log_run_summary(spec, write_run_summary(spec, out, summary_options), "launch");
  return {0, true};
}

std::string death_message(const fs::path& log) {
  std::ifstream in(log);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  // What glibc's assert, the C++ runtime, robosync's logger (spdlog's levels) and Fast DDS's
  // ("[RTPS_... Error]") print before a death; a bare abort() prints nothing.
  static const char* const kCauses[] = {"Assertion `", "Assertion '", "terminate called", "what():", "[error]",
                                        "[critical]", " Error]", "Segmentation fault", "stack smashing"};
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) {
    for (const char* cause : kCauses) {
      if (it->find(cause) != std::string::npos) return *it;
    }
  }
  return {};
}

}  // namespace robosync::deploy
