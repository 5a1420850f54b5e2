// robosync scale: one `robosync launch` per (N, rate), its agents' counters gathered per N.
#include "robosync/cli/scale.hpp"

#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "robosync/agent/realtime.hpp"
#include "robosync/cli/measure.hpp"
#include "robosync/cli/plot.hpp"
#include "robosync/cli/process_main.hpp"
#include "robosync/cli/spawn.hpp"

namespace robosync::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr auto num = finite_or_null;
constexpr auto get = number_at;

/// Runs `robosync launch` on one generated swarm and reduces its summary to one row.
json run_point(const ScaleOptions& o, int n, int rate, int index) {
  const std::string tag = fmt::format("n{}_{}hz", n, rate);
  const fs::path dir = o.out / tag;
  fs::create_directories(dir);
  const std::string name = fmt::format("scale-{}-{}", ::getpid() % 100000, index);
  const fs::path swarm = dir / "swarm.yaml";
  std::ofstream(swarm) << scale_swarm_yaml(name, n, rate, o.duration_s, o.domain, o.middleware, o.transports);
  fs::remove(dir / "summary.json");
  const std::int64_t t_launch = agent::steady_now();
  const int status = spawn_and_wait(own_exe(), {"launch", swarm.string(), "--out", dir.string(), "--no-plots"}, dir / "launch.log");
  const double wall = static_cast<double>(agent::steady_now() - t_launch) * 1e-9;
  json row = {{"agents", n}, {"rate_hz", rate}, {"dir", tag}, {"launch_exit", describe_exit(status)}, {"wall_s", wall}};
  std::ifstream in(dir / "summary.json");
  row["ok"] = WIFEXITED(status) && WEXITSTATUS(status) == 0 && in.good();
  if (!in) {
    spdlog::error("scale: N={} at {} Hz: launch {} without a summary (see {})", n, rate, describe_exit(status),
                  (dir / "launch.log").string());
    return row;
  }
  const json s = json::parse(in);
  double steps = 0, overruns = 0, lost = 0, received = 0, late = 0;
  std::vector<double> age_p50, age_p99, cpu_pct, heard;
  for (const auto& [id, r] : s["robots"].items()) {
    steps += get(r, "steps");
    overruns += get(r, "overruns");
    late += get(r, "late_wakeups");
    lost += get(r, "samples_lost");
    received += get(r, "samples_received");
    if (r.contains("peer_age_us")) {
      age_p50.push_back(get(r["peer_age_us"], "p50"));
      age_p99.push_back(get(r["peer_age_us"], "p99"));
    }
    const double run_wall = get(r, "run_wall_s");
    if (run_wall > 0) cpu_pct.push_back(100.0 * get(r, "cpu_run_s") / run_wall);
    const double h = get(r, "all_peers_heard_ns");
    if (h > 0) heard.push_back((h - static_cast<double>(t_launch)) * 1e-6);
  }
  auto median = [](std::vector<double> v) -> double {
    std::erase_if(v, [](double x) { return !std::isfinite(x); });
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto maxv = [](const std::vector<double>& v) -> double {
    double m = NAN;
    for (const double x : v) m = std::isfinite(m) ? std::max(m, x) : x;
    return m;
  };
  row["steps"] = steps;
  row["overruns"] = overruns;
  row["overrun_pct"] = num(steps > 0 ? 100.0 * overruns / steps : NAN);
  row["late_wakeups"] = late;
  row["samples_lost"] = lost;
  row["samples_received"] = received;
  row["lost_pct"] = num(lost + received > 0 ? 100.0 * lost / (lost + received) : NAN);
  // All matched: the last agent to have heard every peer, from the launch command.
  row["discovery_ms"] = num(static_cast<int>(heard.size()) == n ? maxv(heard) : NAN);
  row["peer_age_us"] = {{"p50", num(median(age_p50))}, {"p99", num(median(age_p99))}, {"p99_max", num(maxv(age_p99))}};
  row["cpu_pct_per_agent"] = {{"median", num(median(cpu_pct))}, {"max", num(maxv(cpu_pct))}};
  // A diverged swarm has NaN errors, written as null: json::value() with a number default throws
  // on null (it stopped `robosync scale` at the first swarm too large for the machine).
  row["max_final_sync_error"] = num(get(s, "max_final_sync_error"));
  row["max_final_tracking_error"] = num(get(s, "max_final_tracking_error"));
  row["converged"] = s.value("converged", false);
  row["safe_stops"] = s.contains("safe_stops") ? s["safe_stops"].size() : 0U;
  return row;
}

void write_plots(const ScaleOptions& o, const json& rows) {
  if (!o.plots || !gnuplot_available()) return;
  auto panel = [&](const std::string& title, const std::string& ylabel, bool logy, auto value) {
    Panel p{title, "agents N", ylabel, true, logy, {}, false};
    for (const int rate : o.rates) {
      Series s{std::to_string(rate) + " Hz", {}, {}, "linespoints"};
      for (const auto& r : rows) {
        if (r["rate_hz"] != rate) continue;
        s.x.push_back(r["agents"].get<double>());
        s.y.push_back(value(r));
      }
      p.series.push_back(std::move(s));
    }
    return p;
  };
  // A failed point has only its exit status: every figure of it is NaN (a gap in the curve).
  auto field = [](const json& r, const char* a, const char* b = nullptr) -> double {
    if (!r.contains(a)) return NAN;
    const json& x = b == nullptr ? r[a] : (r[a].is_object() && r[a].contains(b) ? r[a][b] : json());
    return x.is_number() ? x.get<double>() : NAN;
  };
  std::vector<Panel> panels{
      panel("overruns", "% of steps", false, [&](const json& r) { return field(r, "overrun_pct"); }),
      panel("discovery: launch to all peers heard", "ms", true, [&](const json& r) { return field(r, "discovery_ms"); }),
      panel("peer sample age p50 (median over agents)", "us", true, [&](const json& r) { return field(r, "peer_age_us", "p50"); }),
      panel("peer sample age p99 (median over agents)", "us", true, [&](const json& r) { return field(r, "peer_age_us", "p99"); }),
      panel("CPU per agent during the run (median)", "% of one core", false,
            [&](const json& r) { return field(r, "cpu_pct_per_agent", "median"); }),
      panel("lost samples (sequence gaps)", "% of samples", false, [&](const json& r) { return field(r, "lost_pct"); })};
  write_png(panels, o.out / "scale.png", 2, 1200, 360);
}

}  // namespace

std::string scale_swarm_yaml(const std::string& name, int agents, int rate_hz, double duration_s, int domain,
                             const std::string& middleware, const std::string& transports) {
  std::string y = fmt::format(
      "# Generated by `robosync scale`: {} two-link arms, all-to-all, {} Hz.\n"
      "name: {}\ncontrol_period: {}\nduration: {}\nintegration_substeps: 1\nlog_every: {}\n"
      "defaults:\n  plant: {{type: planar, plane: vertical, links: [{{length: 0.5, mass: 2.0}}, {{length: 0.4, mass: 1.5}}]}}\n"
      "  controller: {{type: pdplus, kp: 100, kd: 20}}\nrobots:\n",
      agents, rate_hz, name, 1.0 / rate_hz, duration_s, std::max(1, rate_hz / 100));
  for (int i = 0; i < agents; ++i) {
    y += fmt::format("  - {{id: a{:02d}, initial: {{q: [{:.3f}, {:.3f}]}}}}\n", i, 0.4 - 0.8 * i / std::max(1, agents - 1),
                     -0.3 + 0.6 * i / std::max(1, agents - 1));
  }
  y += "coupling: {topology: all-to-all, gain: 1.0}\n"
       "trajectory: {type: sinusoid, amplitude: [0.5, 0.3], frequency: 0.25}\n";
  y += fmt::format("dds: {{domain: {}, middleware: {}, transports: {}}}\n", domain, middleware, transports);
  // 32 processes discover each other slowly on 2 cores: give the barrier time.
  y += "runtime: {ready_timeout: 90}\n";
  return y;
}

int run_scale(const ScaleOptions& o) {
  for (const int n : o.agents) {
    if (n < 2 || n > 60) throw std::invalid_argument("scale: --n: each in [2, 60]");
  }
  for (const int r : o.rates) {
    if (r < 1 || r > 10000) throw std::invalid_argument("scale: --rates: each in [1, 10000] Hz");
  }
  fs::create_directories(o.out);
  install_stop_signals();
  const std::int64_t t0 = agent::steady_now();
  json rows = json::array();
  int index = 0;
  for (const int rate : o.rates) {
    for (const int n : o.agents) {
      if (g_stop_requested) break;
      spdlog::info("scale: [{}/{}] N = {} at {} Hz, {} s", index + 1, o.rates.size() * o.agents.size(), n, rate, o.duration_s);
      json r = run_point(o, n, rate, index++);
      spdlog::info("scale: N = {:2d} {:5d} Hz: overruns {} %, discovery {} ms, peer age p50/p99 {}/{} us, cpu/agent {} %, "
                   "lost {} %",
                   n, rate, r.value("overrun_pct", json()).dump(), r.value("discovery_ms", json()).dump(),
                   r.contains("peer_age_us") ? r["peer_age_us"]["p50"].dump() : "-",
                   r.contains("peer_age_us") ? r["peer_age_us"]["p99"].dump() : "-",
                   r.contains("cpu_pct_per_agent") ? r["cpu_pct_per_agent"]["median"].dump() : "-",
                   r.value("lost_pct", json()).dump());
      rows.push_back(std::move(r));
    }
  }
  // The largest N that held each rate with under 1 % overruns (every smaller N too).
  json holds = json::object();
  for (const int rate : o.rates) {
    int best = 0;
    for (const int n : o.agents) {
      bool ok = false;
      for (const auto& r : rows) {
        if (r["agents"] == n && r["rate_hz"] == rate && r["ok"].get<bool>() && r["overrun_pct"].is_number() &&
            r["overrun_pct"].get<double>() < 1.0) {
          ok = true;
        }
      }
      if (!ok) break;
      best = n;
    }
    holds[std::to_string(rate)] = best;
  }
  const json summary = {{"tool", "robosync scale"},
                        {"command", o.command_line},
                        {"duration_s", o.duration_s},
                        {"middleware", o.middleware},
                        {"transports", o.transports},
                        {"domain", o.domain},
                        {"cores", std::thread::hardware_concurrency()},
                        {"wall_s", static_cast<double>(agent::steady_now() - t0) * 1e-9},
                        {"points", rows},
                        {"largest_n_under_1pct_overruns", holds}};
  std::ofstream(o.out / "summary.json") << summary.dump(2) << '\n';
  std::ofstream csv(o.out / "scale.csv");
  csv << "agents,rate_hz,ok,steps,overruns,overrun_pct,discovery_ms,peer_age_p50_us,peer_age_p99_us,cpu_pct_per_agent,"
         "samples_lost,lost_pct\n";
  auto f = [](const json& j) { return j.is_number() ? fmt::format("{:.3f}", j.get<double>()) : std::string("nan"); };
  for (const auto& r : rows) {
    const bool full = r.contains("peer_age_us");
    csv << r["agents"] << ',' << r["rate_hz"] << ',' << r["ok"] << ',' << f(r.value("steps", json())) << ','
        << f(r.value("overruns", json())) << ',' << f(r.value("overrun_pct", json())) << ','
        << f(r.value("discovery_ms", json())) << ',' << (full ? f(r["peer_age_us"]["p50"]) : "nan") << ','
        << (full ? f(r["peer_age_us"]["p99"]) : "nan") << ',' << (full ? f(r["cpu_pct_per_agent"]["median"]) : "nan")
        << ',' << f(r.value("samples_lost", json())) << ',' << f(r.value("lost_pct", json())) << '\n';
  }
  write_plots(o, rows);
  for (const auto& [rate, n] : holds.items()) spdlog::info("scale: largest N at {} Hz with < 1 % overruns: {}", rate, n.dump());
  if (g_stop_requested) return 130;
  for (const auto& r : rows) {
    if (!r["ok"].get<bool>()) return 1;
  }
  return 0;
}

}  // namespace robosync::cli
