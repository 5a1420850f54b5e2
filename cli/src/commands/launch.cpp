// robosync launch: the coordinator and one agent process per robot on this machine, supervised;
// their per-robot outputs merged into the same files `robosync sim` writes.
#include <fmt/format.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "commands.hpp"
#include "discovery_servers.hpp"
#include "robosync/agent/realtime.hpp"
#include "robosync/cli/report.hpp"
#include "robosync/cli/plot.hpp"
#include "robosync/cli/run_outputs.hpp"
#include "robosync/cli/spawn.hpp"
#include "robosync/cli/swarm_spec.hpp"
#include "robosync/control/metrics.hpp"

namespace robosync::cli::commands {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

volatile sig_atomic_t g_interrupted = 0;
void on_sigint(int) { g_interrupted = 1; }

struct LaunchArgs {
  std::string file;
  std::string out;
  std::optional<int> domain;
  std::optional<std::string> middleware;
  bool no_plots = false;
  bool report = false;
};

struct Child {
  std::string name;  // robot id or "coordinator"
  pid_t pid = -1;
  bool running = false;
  int status = 0;
};

fs::path own_dir() { return own_exe().parent_path(); }

void signal_all(std::vector<Child>& children, int sig) {
  for (auto& c : children) {
    if (c.running) ::kill(c.pid, sig);
  }
}

/// Waits for every child, forwarding Ctrl-C. Returns false when one failed (already reported).
bool supervise(std::vector<Child>& children, const fs::path& out, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  bool forwarded = false;
  bool ok = true;
  while (std::any_of(children.begin(), children.end(), [](const Child& c) { return c.running; })) {
    if (g_interrupted && !forwarded) {
      spdlog::warn("launch: interrupted: stopping every process");
      signal_all(children, SIGINT);
      forwarded = true;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      spdlog::error("launch: the run did not end within {:.0f} s: terminating it", timeout_s);
      signal_all(children, SIGTERM);
      std::this_thread::sleep_for(std::chrono::seconds(2));
      signal_all(children, SIGKILL);
      ok = false;
    }
    for (auto& c : children) {
      if (!c.running) continue;
      int status = 0;
      if (::waitpid(c.pid, &status, WNOHANG) == c.pid) {
        c.running = false;
        c.status = status;
        const bool clean = WIFEXITED(status) && (WEXITSTATUS(status) == 0 || (forwarded && WEXITSTATUS(status) == 130));
        if (!clean && ok) {
          spdlog::error("launch: {} (pid {}) {}; see {}", c.name, c.pid, describe_exit(status),
                        c.name == "coordinator" ? std::string("the output above") : (out / (c.name + ".log")).string());
          ok = false;
          signal_all(children, SIGTERM);
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return ok && !g_interrupted;
}

/// Reads every agent's CSV and JSON, recomputes the swarm's errors on the common time grid and
/// writes summary.json (the fields of `robosync sim` plus the per-process ones) and errors.png.
/// Discovery as the coordinator saw it (coordinator.json), timed from `launch_start` (the steady
/// clock every process on the host shares): when each agent was first seen and first ready
/// (hearing all its peers), and when all were.
json discovery_summary(const SwarmSpec& spec, const fs::path& out, transport::TimeNs launch_start) {
  std::ifstream in(out / "coordinator.json");
  if (!in) return json::object();
  const json c = json::parse(in);
  auto since = [&](const json& ns) { return static_cast<double>(ns.get<transport::TimeNs>() - launch_start) * 1e-9; };
  json d = {{"mode", transport::to_string(spec.dds.discovery.mode)},
            {"all_ready_s", since(c.at("all_ready_steady_ns"))},
            {"coordinator_up_s", since(c.at("coordinator_start_steady_ns"))}};
  const json agents = c.value("agents", json::object());  // not a temporary in the range-for: items() would dangle
  for (const auto& [id, a] : agents.items()) {
    if (a.contains("first_seen_steady_ns")) d["agents"][id]["first_seen_s"] = since(a["first_seen_steady_ns"]);
    if (a.contains("ready_steady_ns")) d["agents"][id]["ready_s"] = since(a["ready_steady_ns"]);
  }
  return d;
}

json merge(const SwarmSpec& spec, const fs::path& out, const std::vector<Child>& children, bool plots,
           transport::TimeNs launch_start) {
  const int dim = spec.dim();
  const std::size_t p = spec.robots.size();
  std::vector<StateLog> logs;
  std::vector<json> reports;
  for (const auto& r : spec.robots) {
    logs.push_back(read_state_csv(out / (r.id + ".csv"), r.dof()));
    if (logs.back().task_space() != spec.task_space()) {
      throw std::runtime_error("launch: " + (out / (r.id + ".csv")).string() + " is not a " +
                               control::to_string(spec.coupling.space) + "-space log");
    }
    std::ifstream in(out / (r.id + ".json"));
    reports.push_back(in ? json::parse(in) : json::object());
  }
  // Agents log at their actual sampling instants (a late step is late): compare every robot at
  // the instants of the first one's rows that lie inside all logs, interpolating linearly.
  // The errors are in the coupling space: the end-effector x in a task-space swarm.
  auto position_at = [&](const StateLog& log, double t, Vector& q_at) {
    const auto& y = spec.task_space() ? log.x : log.q;
    const auto it = std::lower_bound(log.t.begin(), log.t.end(), t);
    if (it == log.t.end() || (it == log.t.begin() && *it > t)) return false;
    const auto hi = static_cast<std::size_t>(it - log.t.begin());
    if (log.t[hi] == t || hi == 0) {
      q_at = y[hi];
      return true;
    }
    const double w = (t - log.t[hi - 1]) / (log.t[hi] - log.t[hi - 1]);
    q_at = (1.0 - w) * y[hi - 1] + w * y[hi];
    return true;
  };
  const auto graph = make_coupling_graph(spec);
  control::SwarmMetrics metrics(graph);
  const auto trajectory = make_trajectory(spec.trajectory, dim);
  auto truth = trajectory->make_sample();
  std::vector<Vector> q(p), desired(p);
  std::vector<ErrorSeries> series(p);
  long common = 0;
  for (const double t : logs[0].t) {
    bool everywhere = true;
    for (std::size_t i = 0; i < p && everywhere; ++i) everywhere = position_at(logs[i], t, q[i]);
    if (!everywhere) continue;
    trajectory->evaluate(t, truth);
    for (std::size_t i = 0; i < p; ++i) desired[i] = truth.pos;
    metrics.add(q, desired);
    for (std::size_t i = 0; i < p; ++i) {
      series[i].t.push_back(t);
      series[i].sync.push_back(metrics.last_sync(static_cast<int>(i)));
      series[i].tracking.push_back(metrics.last_tracking(static_cast<int>(i)));
    }
    ++common;
  }
  if (common == 0) throw std::runtime_error("launch: the agents' logs share no common instant: nothing to compare");

  json robots = json::object();
  double max_sync = 0.0, max_track = 0.0;
  for (std::size_t i = 0; i < p; ++i) {
    const auto& id = spec.robots[i].id;
    const auto& rep = reports[i];
    const auto child = std::find_if(children.begin(), children.end(), [&](const Child& c) { return c.name == id; });
    json r = rep;
    r["pid"] = child != children.end() ? child->pid : -1;
    r["final_sync_error"] = metrics.sync(static_cast<int>(i)).final;
    r["max_sync_error"] = metrics.sync(static_cast<int>(i)).max;
    r["rms_sync_error"] = metrics.sync(static_cast<int>(i)).rms();
    r["final_tracking_error"] = metrics.tracking(static_cast<int>(i)).final;
    r["max_tracking_error"] = metrics.tracking(static_cast<int>(i)).max;
    r["rms_tracking_error"] = metrics.tracking(static_cast<int>(i)).rms();
    r.erase("robot");
    robots[id] = r;
    max_sync = std::max(max_sync, metrics.sync(static_cast<int>(i)).final);
    max_track = std::max(max_track, metrics.tracking(static_cast<int>(i)).final);
    series[i].id = id;
  }
  // Which agents stopped themselves and why, and every refused peer sample by reason, swarm-wide.
  json safe_stops = json::array();
  json dropped = json::object();
  bool all_completed = true;
  for (const auto& [id, r] : robots.items()) {
    const json stop = r.value("safe_stop", json::object());
    if (stop.value("tripped", false)) {
      json e = stop;
      e.erase("tripped");
      e["robot"] = id;
      safe_stops.push_back(e);
    }
    const json d = r.value("dropped", json::object());
    for (const auto& [reason, n] : d.items()) {
      if (n.is_number_unsigned()) dropped[reason] = dropped.value(reason, std::uint64_t{0}) + n.get<std::uint64_t>();
    }
    all_completed = all_completed && r.value("completed", false);
  }
  const bool diverged = !std::isfinite(max_sync) || !std::isfinite(max_track);
  json summary = {{"swarm", spec.name},
                  {"source", spec.source.string()},
                  {"mode", "launch"},
                  {"units", spec.units()},
                  {"coupling_space", control::to_string(spec.coupling.space)},
                  {"control_period", spec.control_period_s},
                  {"duration", spec.duration_s},
                  {"dds_domain", spec.dds.domain},
                  {"steps", std::lround(spec.duration_s / spec.control_period_s) + 1},
                  {"compared_instants", common},
                  {"max_final_sync_error", max_sync},
                  {"max_final_tracking_error", max_track},
                  {"diverged", diverged},
                  // Every agent ran to the end under its controller with finite errors (no NaN
                  // run, no safe stop, no agent that ended early): only then are the errors above
                  // a convergence result at all.
                  {"converged", !diverged && safe_stops.empty() && all_completed},
                  {"safe_stops", safe_stops},
                  {"dropped", dropped},
                  {"discovery", discovery_summary(spec, out, launch_start)},
                  {"robots", robots}};
  std::ofstream(out / "summary.json") << summary.dump(2) << '\n';
  if (plots && gnuplot_available()) write_error_plot(series, out / "errors.png", spec.units());
  return summary;
}

int run(const LaunchArgs& a) {
  SwarmSpec spec = load_swarm_file(a.file);
  if (a.domain) spec.dds.domain = *a.domain;
  if (a.middleware == std::string("cyclonedds") && spec.dds.discovery.mode == transport::DiscoveryMode::Server) {
    throw std::invalid_argument("launch: --middleware cyclonedds with dds.discovery mode server: Cyclone DDS cannot be a "
                                "client of a Fast DDS Discovery Server (use mode peers)");
  }
  const fs::path out = fs::absolute(a.out);
  fs::create_directories(out);
  for (const auto& r : spec.robots) {
    fs::remove(out / (r.id + ".csv"));
    fs::remove(out / (r.id + ".json"));
  }
  fs::remove(out / "coordinator.json");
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
  if (spec.dds.discovery.mode == transport::DiscoveryMode::Server && spec.dds.start_discovery_server) {
    servers.emplace(spec.dds.discovery.servers, out);
    spdlog::info("launch: {} Fast DDS discovery server(s) running (logs in {})", spec.dds.discovery.servers.size(), out.string());
  }

  struct sigaction sa {};
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  std::vector<Child> children;
  for (const auto& r : spec.robots) {
    auto args = common;
    args.insert(args.end(), {"--robot", r.id, "--out", out.string()});
    children.push_back({r.id, spawn(agent_exe, args, out / (r.id + ".log")), true, 0});
  }
  auto coordinator_args = common;
  coordinator_args.insert(coordinator_args.end(), {"--out", out.string()});
  children.push_back({"coordinator", spawn(coordinator_exe, coordinator_args, std::nullopt), true, 0});
  spdlog::info("launch: swarm '{}': coordinator and {} agents started on DDS domain {} (logs in {})", spec.name,
               spec.robots.size(), spec.dds.domain, out.string());

  const double timeout = spec.runtime.ready_timeout_s + spec.runtime.start_delay_s + spec.duration_s + 30.0;
  const bool ok = supervise(children, out, timeout);
  if (servers && !servers->failed().empty()) spdlog::warn("launch: discovery server(s) ended during the run: {}", servers->failed());
  servers.reset();
  if (!ok) {
    spdlog::error("launch: the run failed{}", g_interrupted ? " (interrupted)" : "");
    return g_interrupted ? 130 : 1;
  }
  const json s = merge(spec, out, children, !a.no_plots, launch_start);
  // NaN is written as null (an agent that used no peer sample has no age percentiles): print it
  // as nan, never fail on it.
  const auto number = [](const json& j, const char* key) {
    return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::numeric_limits<double>::quiet_NaN();
  };
  for (const auto& r : spec.robots) {
    const auto& j = s["robots"][r.id];
    spdlog::info("launch: {:>12}  final sync {:.3e}  final tracking {:.3e} {}  overruns {}  peer age p99 {} us", r.id,
                 number(j, "final_sync_error"), number(j, "final_tracking_error"), spec.units(), j.value("overruns", 0),
                 j.contains("peer_age_us") ? number(j["peer_age_us"], "p99") : std::numeric_limits<double>::quiet_NaN());
  }
  for (const auto& stop : s["safe_stops"]) {
    spdlog::error("launch: {} made a safe stop at t = {:.3f} s: {}{}", stop["robot"].get<std::string>(),
                  stop["t"].get<double>(), stop["reason"].get<std::string>(),
                  stop.contains("joint") ? fmt::format(" (joint {}: {:.6g} beyond {:.6g})", stop["joint"].get<int>(),
                                                       stop["value"].get<double>(), stop["limit"].get<double>())
                                         : std::string());
  }
  if (!s["dropped"].empty()) spdlog::info("launch: peer samples dropped, by reason: {}", s["dropped"].dump());
  if (s["discovery"].contains("all_ready_s")) {
    spdlog::info("launch: discovery ({}): all agents ready {:.3f} s after launch", s["discovery"]["mode"].get<std::string>(),
                 s["discovery"]["all_ready_s"].get<double>());
  }
  spdlog::info("launch: max final sync error {:.3e} {}, max final tracking error {:.3e} {}", number(s, "max_final_sync_error"),
               spec.units(), number(s, "max_final_tracking_error"), spec.units());
  if (a.report) write_report(out);
  std::cout << "results: " << out.string() << " (summary.json, errors.png, and per robot <id>.csv, <id>.json, <id>.log)\n";
  return 0;
}

}  // namespace

void add_launch(CLI::App& app, Result& result) {
  auto a = std::make_shared<LaunchArgs>();
  auto* cmd = app.add_subcommand("launch", "run the swarm as separate processes on DDS: a coordinator and one agent per robot");
  cmd->add_option("swarm", a->file, "swarm YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "output directory")->required();
  cmd->add_option("--domain", a->domain, "override the swarm file's DDS domain")->check(CLI::Range(0, 232));
  cmd->add_option("--middleware", a->middleware,
                  "run the coordinator and every agent on this DDS implementation (overrides the swarm file)")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  cmd->add_flag("--no-plots", a->no_plots, "do not render DIR/errors.png");
  cmd->add_flag("--report", a->report, "also write DIR/report.html and DIR/report.md (robosync report)");
  cmd->callback([a, &result] { result.exit_code = run(*a); });
}

}  // namespace robosync::cli::commands
