// Merging a distributed run's per-process files into the summary `robosync sim` writes.
#include "robosync/swarm/run_summary.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <utility>

#include "robosync/plot/plot.hpp"
#include "robosync/swarm/log_writer.hpp"
#include "robosync/swarm/run_outputs.hpp"
#include "robosync/control/metrics.hpp"

namespace robosync::swarm {

using namespace plot;

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// DIR/coordinator.json, or an empty object when there is none or it is not JSON (a coordinator
/// killed while writing it, a disk that was full): the summary goes on without it, and says so.
json read_coordinator_json(const fs::path& dir) {
  std::ifstream in(dir / "coordinator.json");
  if (!in) return json::object();
  json c = json::parse(in, nullptr, false);
  if (c.is_discarded() || !c.is_object()) {
    spdlog::warn("summary: {} is not valid JSON (cut short?): no discovery or clock figures", (dir / "coordinator.json").string());
    return json::object();
  }
  return c;
}

/// Discovery as the coordinator saw it (coordinator.json), timed from `origin`: when each agent
/// was first seen and first ready (hearing all its peers), and when all were.
json discovery_summary(const SwarmSpec& spec, const fs::path& dir, std::optional<transport::TimeNs> origin) {
  const json c = read_coordinator_json(dir);
  if (!c.contains("coordinator_start_steady_ns") || !c.contains("all_ready_steady_ns")) return json::object();
  const transport::TimeNs from = origin ? *origin : c.at("coordinator_start_steady_ns").get<transport::TimeNs>();
  auto since = [&](const json& ns) { return static_cast<double>(ns.get<transport::TimeNs>() - from) * 1e-9; };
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

/// The coordinator's clock check (coordinator.json, docs/hosts.md "Clock check"): the swarm-wide
/// figures, and per robot its estimate without the list of exchanges (that stays in
/// coordinator.json). Empty objects when the coordinator wrote none.
std::pair<json, std::map<std::string, json>> clock_summary(const fs::path& dir) {
  const json c = read_coordinator_json(dir);
  std::map<std::string, json> per_robot;
  const json agents = c.value("agents", json::object());
  for (const auto& [id, a] : agents.items()) {
    if (!a.contains("clock")) continue;
    json r = a["clock"];
    r.erase("exchanges");
    per_robot[id] = r;
  }
  return {c.value("clock", json::object()), per_robot};
}

/// NaN is written as null (an agent that used no peer sample has no age percentiles).
double number(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::vector<std::string> merge_run_folders(const SwarmSpec& spec, const std::vector<fs::path>& dirs, const fs::path& out) {
  std::vector<std::string> copied;
  fs::create_directories(out);
  const auto same = [&](const fs::path& a) { return fs::exists(out) && fs::equivalent(a, out); };
  auto bring = [&](const fs::path& from_dir, const std::string& name) {
    const fs::path from = from_dir / name;
    if (!fs::exists(from) || same(from_dir)) return;
    fs::copy_file(from, out / name, fs::copy_options::overwrite_existing);
    copied.push_back(from.string() + " -> " + (out / name).string());
  };
  for (const auto& r : spec.robots) {
    std::vector<fs::path> with;
    for (const auto& d : dirs) {
      if (fs::exists(d / (r.id + ".csv"))) with.push_back(d);
    }
    if (with.size() != 1) {
      std::string where;
      for (const auto& d : (with.empty() ? dirs : with)) where += (where.empty() ? "" : ", ") + d.string();
      throw std::runtime_error("summarize: " + r.id + ".csv is " + (with.empty() ? "in none of " : "in more than one of ") +
                               where + (with.empty() ? " (did agent " + r.id + " run on a host whose folder is missing?)"
                                                     : ": give each robot's folder once"));
    }
    for (const char* ext : {".csv", ".json", ".log"}) bring(with.front(), r.id + ext);
  }
  for (const auto& d : dirs) {
    if (fs::exists(d / "coordinator.json")) {
      bring(d, "coordinator.json");
      break;
    }
  }
  return copied;
}

json write_run_summary(const SwarmSpec& spec, const fs::path& dir, const RunSummaryOptions& options) {
  const int dim = spec.dim();
  const std::size_t p = spec.robots.size();
  std::vector<StateLog> logs;
  std::vector<json> reports;
  for (const auto& r : spec.robots) {
    const fs::path csv = dir / (r.id + ".csv");
    if (!fs::exists(csv)) throw std::runtime_error("summary: " + csv.string() + " is missing (did agent " + r.id + " run?)");
    logs.push_back(read_state_csv(csv, r.dof()));
    if (logs.back().task_space() != spec.task_space()) {
      throw std::runtime_error("summary: " + csv.string() + " is not a " + control::to_string(spec.coupling.space) + "-space log");
    }
    std::ifstream in(dir / (r.id + ".json"));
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
  if (common == 0) throw std::runtime_error("summary: the agents' logs in " + dir.string() + " share no common instant: nothing to compare");

  json robots = json::object();
  double max_sync = 0.0, max_track = 0.0;
  const auto [swarm_clock, robot_clocks] = clock_summary(dir);
  for (std::size_t i = 0; i < p; ++i) {
    const auto& id = spec.robots[i].id;
    json r = reports[i];
    if (const auto extra = options.per_robot.find(id); extra != options.per_robot.end()) r.update(extra->second);
    // The agent's own JSON has "clock" too (its swarm-minus-monotonic offset): the coordinator's
    // measurement joins it.
    if (const auto c = robot_clocks.find(id); c != robot_clocks.end()) r["clock"].update(c->second);
    r["final_sync_error"] = metrics.sync(static_cast<int>(i)).final;
    r["max_sync_error"] = metrics.sync(static_cast<int>(i)).max;
    r["rms_sync_error"] = metrics.sync(static_cast<int>(i)).rms();
    r["final_tracking_error"] = metrics.tracking(static_cast<int>(i)).final;
    r["max_tracking_error"] = metrics.tracking(static_cast<int>(i)).max;
    r["rms_tracking_error"] = metrics.tracking(static_cast<int>(i)).rms();
    r.erase("robot");
    robots[id] = r;
    max_sync = control::max_or_nan(max_sync, metrics.sync(static_cast<int>(i)).final);
    max_track = control::max_or_nan(max_track, metrics.tracking(static_cast<int>(i)).final);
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
                  {"mode", options.mode},
                  {"units", spec.units()},
                  {"coupling_space", control::to_string(spec.coupling.space)},
                  {"control_period", spec.control_period_s},
                  {"duration", spec.duration_s},
                  {"dds_domain", spec.dds.domain},
                  {"secured", spec.dds.secured()},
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
                  {"discovery", discovery_summary(spec, dir, options.started_at)},
                  {"max_clock_offset_us", swarm_clock.value("max_clock_offset_us", json(nullptr))},
                  {"clock", swarm_clock},
                  {"robots", robots}};
  // Into the space `launch` took at its start, where it did: a disk the logs filled still takes it.
  if (const auto failed = write_reserved(dir / "summary.json", summary.dump(2) + '\n'); !failed.empty()) {
    spdlog::error("summary: cannot write summary.json: {}", failed);
  }
  if (options.plots && gnuplot_available()) {
    try {
      write_error_plot(series, dir / "errors.png", spec.units());
    } catch (const std::exception& e) {
      spdlog::error("summary: no errors.png: {}", e.what());
    }
  }
  return summary;
}

void log_run_summary(const SwarmSpec& spec, const json& s, const std::string& who) {
  for (const auto& r : spec.robots) {
    const auto& j = s["robots"][r.id];
    spdlog::info("{}: {:>12}  final sync {:.3e}  final tracking {:.3e} {}  overruns {}  peer age p99 {} us", who, r.id,
                 number(j, "final_sync_error"), number(j, "final_tracking_error"), spec.units(), j.value("overruns", 0),
                 j.contains("peer_age_us") ? number(j["peer_age_us"], "p99") : std::numeric_limits<double>::quiet_NaN());
  }
  for (const auto& stop : s["safe_stops"]) {
    spdlog::error("{}: {} made a safe stop at t = {:.3f} s: {}{}", who, stop["robot"].get<std::string>(),
                  stop["t"].get<double>(), stop["reason"].get<std::string>(),
                  stop.contains("joint") ? fmt::format(" (joint {}: {:.6g} beyond {:.6g})", stop["joint"].get<int>(),
                                                       stop["value"].get<double>(), stop["limit"].get<double>())
                                         : std::string());
  }
  if (!s["dropped"].empty()) spdlog::info("{}: peer samples dropped, by reason: {}", who, s["dropped"].dump());
  for (const auto& r : spec.robots) {
    const auto& log = s["robots"][r.id].value("log", nlohmann::json::object());
    if (log.value("rows_lost", std::uint64_t{0}) > 0) {
      spdlog::warn("{}: {}: {} CSV rows not written ({}); the control loop ran on", who, r.id,
                   log["rows_lost"].get<std::uint64_t>(), log.value("error", std::string("?")));
    }
  }
  if (s["discovery"].contains("all_ready_s")) {
    spdlog::info("{}: discovery ({}): all agents ready {:.3f} s after {}", who, s["discovery"]["mode"].get<std::string>(),
                 s["discovery"]["all_ready_s"].get<double>(), who == "launch" ? "launch" : "the coordinator started");
  }
  if (s.contains("max_clock_offset_us") && s["max_clock_offset_us"].is_number()) {
    spdlog::info("{}: clock check: largest offset {:.0f} us (tolerance {:.0f} us)", who, s["max_clock_offset_us"].get<double>(),
                 number(s["clock"], "tolerance_us"));
  }
  spdlog::info("{}: max final sync error {:.3e} {}, max final tracking error {:.3e} {}", who, number(s, "max_final_sync_error"),
               spec.units(), number(s, "max_final_tracking_error"), spec.units());
}

}  // namespace robosync::swarm
