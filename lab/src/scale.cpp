// robosync scale: one `robosync launch` per (N, rate), its agents' counters gathered per N.
#include "robosync/lab/scale.hpp"

#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "robosync/agent/realtime.hpp"
#include "robosync/swarm/measure.hpp"
#include "robosync/plot/plot.hpp"
#include "robosync/swarm/process_main.hpp"
#include "robosync/deploy/spawn.hpp"
#include "robosync/lab/udp_floor.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::lab {

using namespace swarm;
using namespace plot;
using namespace deploy;

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr auto num = finite_or_null;
constexpr auto get = [](const json& j, auto... keys) { return number_at(j, keys...); };

/// The rows of one (variant, rate, N): one per repeat.
std::vector<const json*> rows_of(const json& rows, const std::string& variant, int rate, int n) {
  std::vector<const json*> out;
  for (const auto& r : rows) {
    if (r["variant"] == variant && r["rate_hz"] == rate && r["agents"] == n) out.push_back(&r);
  }
  return out;
}

/// Control periods between two samples of a stream at `hz`: round(rate / HZ), at least 1 (every
/// step: the default 0, or HZ >= rate).
int every_of(int hz, int rate_hz) {
  if (hz <= 0) return 1;
  return std::max(1, static_cast<int>(std::lround(static_cast<double>(rate_hz) / hz)));
}
/// +desired=HZ: the coordinator's q_d stream; +state=HZ: each agent's state stream.
int desired_every(const ScaleVariant& v, int rate_hz) { return every_of(v.desired_hz, rate_hz); }
int state_every(const ScaleVariant& v, int rate_hz) { return every_of(v.state_hz, rate_hz); }

/// A variant's name as a directory suffix ('+' and '=' are awkward in paths and shells).
std::string dir_suffix(const std::string& name) {
  std::string d = name;
  std::replace(d.begin(), d.end(), '+', '-');
  std::replace(d.begin(), d.end(), '=', '-');
  return d;
}

/// The plain-UDP floor of one point (udp_floor.hpp): the generated swarm's coupling graph, its
/// traffic without DDS or robosync, the same row fields as a real swarm's (those it has).
json run_floor_point(const ScaleOptions& o, const ScaleVariant& v, int n, int rate, int repeat, const std::string& tag,
                     const std::string& name, const fs::path& swarm) {
  ScaleVariant dds = v;
  dds.middleware = "fastdds";
  dds.state_layout = "per_robot";
  const std::string yaml = scale_swarm_yaml(name, n, rate, o.duration_s, o.domain, dds, o.topology);
  std::ofstream(swarm) << "# The coupling graph of a plain-UDP floor point: no DDS and no robosync agent ran.\n" << yaml;
  const auto graph = make_coupling_graph(load_swarm_text(yaml, swarm.string()));
  UdpFloorOptions f;
  f.rate_hz = rate;
  f.duration_s = o.duration_s;
  for (int i = 0; i < n; ++i) f.peers.push_back(graph.peers_of(i));
  f.fifo_priority = v.fifo_priority;
  f.receive_thread = v.receive_thread;
  f.desired_every = desired_every(v, rate);
  f.state_every = state_every(v, rate);
  const std::int64_t t0 = agent::steady_now();
  json row = run_udp_floor(f);
  row.update(json{{"agents", n},
                  {"rate_hz", rate},
                  {"variant", v.name},
                  {"middleware", v.middleware},
                  {"transports", "udp"},
                  {"fifo_priority", v.fifo_priority},
                  {"state_layout", v.state_layout},
                  {"desired_hz", static_cast<double>(rate) / f.desired_every},
                  {"state_hz", static_cast<double>(rate) / f.state_every},
                  {"topology", o.topology},
                  {"repeat", repeat},
                  {"dir", tag},
                  {"launch_exit", row["ok"].get<bool>() ? "exit 0" : "a floor process failed"},
                  {"wall_s", static_cast<double>(agent::steady_now() - t0) * 1e-9},
                  {"late_wakeups", nullptr},
                  {"samples_not_coupled", 0},
                  {"discovery_ms", nullptr},
                  {"max_final_sync_error", nullptr},
                  {"max_final_tracking_error", nullptr},
                  {"converged", true},
                  {"safe_stops", 0}});
  for (const auto& why : row["realtime_refused"]) spdlog::warn("scale: {} N = {}: {}", v.name, n, why.get<std::string>());
  return row;
}

/// Runs `robosync launch` on one generated swarm and reduces its summary to one row. With one
/// variant the folder is n<N>_<rate>hz, with several n<N>_<rate>hz_<variant>.
json run_point(const ScaleOptions& o, const ScaleVariant& v, bool several, int n, int rate, int repeat, int index) {
  std::string tag = several ? fmt::format("n{}_{}hz_{}", n, rate, dir_suffix(v.name)) : fmt::format("n{}_{}hz", n, rate);
  if (o.repeats > 1) tag += fmt::format("_r{}", repeat);
  const fs::path dir = o.out / tag;
  fs::create_directories(dir);
  const std::string name = fmt::format("scale-{}-{}", ::getpid() % 100000, index);
  const fs::path swarm = dir / "swarm.yaml";
  if (v.middleware == "udp") return run_floor_point(o, v, n, rate, repeat, tag, name, swarm);
  std::ofstream(swarm) << scale_swarm_yaml(name, n, rate, o.duration_s, o.domain, v, o.topology);
  fs::remove(dir / "summary.json");
  const std::int64_t t_launch = agent::steady_now();
  const int status = spawn_and_wait(own_exe(), {"launch", swarm.string(), "--out", dir.string(), "--no-plots"}, dir / "launch.log");
  const double wall = static_cast<double>(agent::steady_now() - t_launch) * 1e-9;
  json row = {{"agents", n},
              {"rate_hz", rate},
              {"variant", v.name},
              {"middleware", v.middleware},
              {"transports", v.transports},
              {"fifo_priority", v.fifo_priority},
              {"state_layout", v.state_layout},
              {"desired_hz", static_cast<double>(rate) / desired_every(v, rate)},
              {"state_hz", static_cast<double>(rate) / state_every(v, rate)},
              {"topology", o.topology},
              {"repeat", repeat},
              {"dir", tag},
              {"launch_exit", describe_exit(status)},
              {"wall_s", wall}};
  std::ifstream in(dir / "summary.json");
  row["ok"] = WIFEXITED(status) && WEXITSTATUS(status) == 0 && in.good();
  if (!in) {
    spdlog::error("scale: N={} at {} Hz ({}): launch {} without a summary (see {})", n, rate, v.name, describe_exit(status),
                  (dir / "launch.log").string());
    return row;
  }
  const json s = json::parse(in);
  double steps = 0, overruns = 0, lost = 0, received = 0, late = 0, unknown = 0;
  std::vector<double> age_p50, age_p99, cpu_pct, heard, wakeups, switches, control_wakeups;
  std::set<std::string> refused;  // what the OS refused of `realtime` (no CAP_SYS_NICE ...), once each
  for (const auto& [id, r] : s["robots"].items()) {
    steps += get(r, "steps");
    overruns += get(r, "overruns");
    late += get(r, "late_wakeups");
    lost += get(r, "samples_lost");
    received += get(r, "samples_received");
    // Samples of robots it is not coupled to: what a shared state partition costs it.
    unknown += get(r, "dropped", "unknown_robot");
    if (r.contains("context_switches")) {
      wakeups.push_back(get(r["context_switches"], "per_step", "wakeups"));
      switches.push_back(get(r["context_switches"], "per_step", "total"));
      control_wakeups.push_back(get(r["context_switches"], "control_per_step", "wakeups"));
    }
    if (r.contains("peer_age_us")) {
      age_p50.push_back(get(r["peer_age_us"], "p50"));
      age_p99.push_back(get(r["peer_age_us"], "p99"));
    }
    const double run_wall = get(r, "run_wall_s");
    if (run_wall > 0) cpu_pct.push_back(100.0 * get(r, "cpu_run_s") / run_wall);
    for (const auto& why : r.value("realtime_warnings", json::array())) {
      if (why.is_string()) refused.insert(why.get<std::string>());
    }
    const double h = get(r, "all_peers_heard_ns");
    if (h > 0) heard.push_back((h - static_cast<double>(t_launch)) * 1e-6);
  }
  auto maxv = [](const std::vector<double>& xs) -> double {
    double m = NAN;
    for (const double x : xs) m = std::isfinite(m) ? std::max(m, x) : x;
    return m;
  };
  row["steps"] = steps;
  row["overruns"] = overruns;
  row["overrun_pct"] = num(steps > 0 ? 100.0 * overruns / steps : NAN);
  row["late_wakeups"] = late;
  row["samples_lost"] = lost;
  row["samples_received"] = received;
  row["lost_pct"] = num(lost + received > 0 ? 100.0 * lost / (lost + received) : NAN);
  row["samples_not_coupled"] = unknown;
  // Per agent and control step, median over agents: every thread's wake-ups (voluntary context
  // switches), all switches, the control thread's own wake-ups.
  row["per_step"] = {{"wakeups", num(median_of(wakeups))},
                     {"switches", num(median_of(switches))},
                     {"control_wakeups", num(median_of(control_wakeups))}};
  // All matched: the last agent to have heard every peer, from the launch command.
  row["discovery_ms"] = num(static_cast<int>(heard.size()) == n ? maxv(heard) : NAN);
  row["peer_age_us"] = {{"p50", num(median_of(age_p50))}, {"p99", num(median_of(age_p99))}, {"p99_max", num(maxv(age_p99))}};
  row["cpu_pct_per_agent"] = {{"median", num(median_of(cpu_pct))}, {"max", num(maxv(cpu_pct))}};
  // The coordinator's share over its streaming loop: the one process whose cost grows with N.
  double coordinator_cpu = NAN;
  if (std::ifstream cin(dir / "coordinator.json"); cin) {
    const json c = json::parse(cin, nullptr, false);
    if (!c.is_discarded() && c.contains("stream") && get(c["stream"], "wall_s") > 0) {
      coordinator_cpu = 100.0 * get(c["stream"], "cpu_s") / get(c["stream"], "wall_s");
    }
  }
  row["coordinator_cpu_pct"] = num(coordinator_cpu);
  // A diverged swarm has NaN errors, written as null: json::value() with a number default throws
  // on null (it stopped `robosync scale` at the first swarm too large for the machine).
  row["max_final_sync_error"] = num(get(s, "max_final_sync_error"));
  row["max_final_tracking_error"] = num(get(s, "max_final_tracking_error"));
  row["converged"] = s.value("converged", false);
  row["safe_stops"] = s.contains("safe_stops") ? s["safe_stops"].size() : 0U;
  if (!row["converged"].get<bool>()) {
    // Its agents hold their arms at rest and drop each other's non-finite samples: overruns, CPU
    // and discovery are still the transport's, peer age and losses are not a working swarm's.
    spdlog::warn("scale: N = {} at {} Hz ({}): the swarm did not converge ({} safe stops, see {}/summary.json)", n, rate,
                 v.name, row["safe_stops"].get<std::size_t>(), (o.out / tag).string());
  }
  // A variant that asked for SCHED_FIFO and did not get it measured something else: say so.
  row["realtime_refused"] = refused;
  for (const auto& why : refused) spdlog::warn("scale: {} N = {}: {}", v.name, n, why);
  return row;
}

void write_plots(const ScaleOptions& o, const std::vector<ScaleVariant>& variants, const json& rows) {
  if (!o.plots || !gnuplot_available()) return;
  auto panel = [&](const std::string& title, const std::string& ylabel, bool logy, auto value) {
    Panel p{title, "agents N", ylabel, true, logy, {}, false};
    for (const auto& v : variants) {
      for (const int rate : o.rates) {
        // One curve per rate, and per variant when several ran side by side.
        Series s{(variants.size() > 1 ? v.name + " " : std::string()) + std::to_string(rate) + " Hz", {}, {}, "linespoints"};
        for (const int n : o.agents) {  // with repeats: their median
          std::vector<double> ys;
          for (const json* r : rows_of(rows, v.name, rate, n)) ys.push_back(value(*r));
          if (ys.empty()) continue;
          s.x.push_back(n);
          s.y.push_back(median_of(ys));
        }
        // A curve with no point at all (the plain-UDP floor has no discovery) is left out: gnuplot
        // refuses a plot whose every point is NaN.
        if (std::any_of(s.y.begin(), s.y.end(), [](double y) { return std::isfinite(y); })) p.series.push_back(std::move(s));
      }
    }
    return p;
  };
  // A failed point has only its exit status: every figure of it is NaN (a gap in the curve).
  std::vector<Panel> panels{
      panel("overruns", "% of steps", false, [&](const json& r) { return get(r, "overrun_pct"); }),
      panel("discovery: launch to all peers heard", "ms", true, [&](const json& r) { return get(r, "discovery_ms"); }),
      panel("peer sample age p50 (median over agents)", "us", true, [&](const json& r) { return get(r, "peer_age_us", "p50"); }),
      panel("peer sample age p99 (median over agents)", "us", true, [&](const json& r) { return get(r, "peer_age_us", "p99"); }),
      panel("CPU per agent during the run (median)", "% of one core", false,
            [&](const json& r) { return get(r, "cpu_pct_per_agent", "median"); }),
      panel("lost samples (sequence gaps)", "% of samples", false, [&](const json& r) { return get(r, "lost_pct"); }),
      panel("wake-ups per agent and control step, all threads (median)", "per step", false,
            [&](const json& r) { return get(r, "per_step", "wakeups"); }),
      panel("samples of uncoupled robots received, all agents", "samples", false,
            [&](const json& r) { return get(r, "samples_not_coupled"); }),
      panel("coordinator CPU while it streams q_d", "% of one core", false,
            [&](const json& r) { return get(r, "coordinator_cpu_pct"); })};
  panels.erase(std::remove_if(panels.begin(), panels.end(), [](const Panel& p) { return p.series.empty(); }), panels.end());
  write_png(panels, o.out / "scale.png", 2, 1200, 360);
}

}  // namespace

namespace {

/// The whole number that is all of `part` after its first `from` characters; -1 when it is not one.
int whole_after(const std::string& part, std::size_t from) {
  std::size_t used = 0;
  int value = -1;
  try {
    value = std::stoi(part.substr(from), &used);
  } catch (const std::exception&) {
    return -1;
  }
  return used == part.size() - from ? value : -1;
}

}  // namespace

ScaleVariant parse_scale_variant(const std::string& spec, int default_fifo) {
  ScaleVariant v;
  v.name = spec;
  std::vector<std::string> parts;
  for (std::size_t at = 0;;) {
    const std::size_t plus = spec.find('+', at);
    parts.push_back(spec.substr(at, plus == std::string::npos ? std::string::npos : plus - at));
    if (plus == std::string::npos) break;
    at = plus + 1;
  }
  auto bad = [&](const std::string& why) {
    return std::invalid_argument("scale: --variants: '" + spec + "': " + why +
                                 " (a variant is <fastdds|cyclonedds>[+udp|+shm][+fifo|+fifo=P][+shared|+per_robot]"
                                 "[+desired=HZ][+state=HZ] or udp[+thread][+fifo|+fifo=P][+desired=HZ][+state=HZ], "
                                 "e.g. cyclonedds+fifo)");
  };
  if (parts[0] != "fastdds" && parts[0] != "cyclonedds" && parts[0] != "udp") throw bad("unknown middleware '" + parts[0] + "'");
  v.middleware = parts[0];
  const bool floor = v.middleware == "udp";
  if (floor) v.state_layout = "none";
  bool transports_given = false, layout_given = false;
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::string& p = parts[i];
    if (floor && p != "thread" && p != "fifo" && p.rfind("fifo=", 0) != 0 && p.rfind("desired=", 0) != 0 &&
        p.rfind("state=", 0) != 0) {
      throw bad("'+" + p + "' is not a setting of the plain-UDP floor (udp[+thread][+fifo|+fifo=P][+desired=HZ][+state=HZ])");
    }
    if (p == "thread") {
      if (!floor) throw bad("'+thread' is a setting of the plain-UDP floor (udp+thread)");
      v.receive_thread = true;
    } else if (p == "shared" || p == "per_robot") {
      if (layout_given) throw bad("two state layouts");
      layout_given = true;
      v.state_layout = p;
    } else if (p == "udp" || p == "shm") {
      if (v.middleware != "fastdds") throw bad("'+" + p + "' is a Fast DDS transport setting");
      if (transports_given) throw bad("two transport settings");
      transports_given = true;
      v.transports = p;
    } else if (p == "fifo") {
      v.fifo_priority = default_fifo > 0 ? default_fifo : 50;
    } else if (p.rfind("fifo=", 0) == 0) {
      const int prio = whole_after(p, 5);
      if (prio < 1 || prio > 99) throw bad("'" + p + "': the priority must be 1..99");
      v.fifo_priority = prio;
    } else if (p.rfind("desired=", 0) == 0) {
      const int hz = whole_after(p, 8);
      if (hz < 1) throw bad("'" + p + "': the desired stream's rate must be a whole number of Hz >= 1");
      v.desired_hz = hz;
    } else if (p.rfind("state=", 0) == 0) {
      const int hz = whole_after(p, 6);
      if (hz < 1) throw bad("'" + p + "': the state stream's rate must be a whole number of Hz >= 1");
      v.state_hz = hz;
    } else {
      throw bad("unknown part '" + p + "'");
    }
  }
  return v;
}

json measure_scheduling_floor(int rate_hz, double duration_s, int fifo_priority) {
  // Its own thread, so that SCHED_FIFO ends with it and never reaches the launches that follow.
  json out;
  std::thread t([&] {
    const auto refused = agent::apply_realtime({fifo_priority, false, -1});
    const std::int64_t period = std::llround(1e9 / rate_hz);
    const long steps = std::max(1L, std::lround(duration_s * rate_hz));
    std::vector<double> lateness_ns;
    lateness_ns.reserve(static_cast<std::size_t>(steps));
    long overruns = 0;
    const std::int64_t start = agent::steady_now() + period;
    for (long k = 0; k < steps && !g_stop_requested; ++k) {
      const std::int64_t deadline = start + k * period;
      agent::sleep_until(deadline, &g_stop_requested);
      const std::int64_t wake = agent::steady_now();
      lateness_ns.push_back(static_cast<double>(wake - deadline));
      if (wake > deadline + period) ++overruns;  // as the agents count it, with no work in the step
    }
    const double done = static_cast<double>(lateness_ns.size());
    out = {{"rate_hz", rate_hz},
           {"fifo_priority", fifo_priority},
           {"steps", lateness_ns.size()},
           {"overruns", overruns},
           {"overrun_pct", finite_or_null(done > 0 ? 100.0 * static_cast<double>(overruns) / done : NAN)},
           {"wakeup_lateness_us", Distribution::of(lateness_ns, 1e-3).to_json()},
           {"refused", refused}};
  });
  t.join();
  return out;
}

std::string scale_swarm_yaml(const std::string& name, int agents, int rate_hz, double duration_s, int domain,
                             const ScaleVariant& v, const std::string& topology) {
  // Gains the sampled loop holds at this rate. PD+ held for a period T diverges once kd·T is a
  // sizeable fraction of the smallest joint inertia (~0.08 kg m² for the second link): kp 100,
  // kd 20 diverged at 100 Hz from N = 2 on (kd·T = 0.2), kd 5 stayed finite but ended 4 rad off
  // (kd·T = 0.05), kd·T = 0.02 tracked at every rate tried from 75 Hz to 1 kHz (robosync sim,
  // docs/scale.md). kp = kd² (about critical damping for the arm's mean inertia), capped at the
  // 1 kHz gains: kp 100, kd 20 from 1 kHz up, as before.
  const double kd = std::min(20.0, 0.02 * rate_hz);
  const double kp = std::min(100.0, kd * kd);
  std::string y = fmt::format(
      "# Generated by `robosync scale`: {} two-link arms, {}, {} Hz.\n"
      "name: {}\ncontrol_period: {}\nduration: {}\nintegration_substeps: 1\nlog_every: {}\n"
      "defaults:\n  plant: {{type: planar, plane: vertical, links: [{{length: 0.5, mass: 2.0}}, {{length: 0.4, mass: 1.5}}]}}\n"
      "  controller: {{type: pdplus, kp: {:g}, kd: {:g}}}\nrobots:\n",
      agents, topology, rate_hz, name, 1.0 / rate_hz, duration_s, std::max(1, rate_hz / 100), kp, kd);
  for (int i = 0; i < agents; ++i) {
    y += fmt::format("  - {{id: a{:02d}, initial: {{q: [{:.3f}, {:.3f}]}}}}\n", i, 0.4 - 0.8 * i / std::max(1, agents - 1),
                     -0.3 + 0.6 * i / std::max(1, agents - 1));
  }
  // A star's center: the first robot.
  y += fmt::format("coupling: {{topology: {}, gain: 1.0{}}}\n", topology, topology == "star" ? ", center: a00" : "");
  y += "trajectory: {type: sinusoid, amplitude: [0.5, 0.3], frequency: 0.25}\n";
  y += fmt::format("dds: {{domain: {}, middleware: {}, transports: {}, state_layout: {}}}\n", domain, v.middleware,
                   v.transports, v.state_layout);
  // 32 processes discover each other slowly on 2 cores: give the barrier time.
  // +desired=HZ, +state=HZ: the q_d stream, the agents' state streams every round(rate / HZ)
  // control periods (every one when HZ >= rate).
  y += "runtime: {ready_timeout: 90";
  if (const int every = desired_every(v, rate_hz); every > 1) {
    y += fmt::format(", desired_period: {}", every / static_cast<double>(rate_hz));
  }
  if (const int every = state_every(v, rate_hz); every > 1) {
    y += fmt::format(", state_period: {}", every / static_cast<double>(rate_hz));
  }
  y += "}\n";
  if (v.fifo_priority > 0) y += fmt::format("realtime: {{fifo_priority: {}}}\n", v.fifo_priority);
  return y;
}

namespace {

/// The largest N that held `rate` with under 1 % overruns, every smaller N too, in `variant`.
/// With repeats, a point holds when every repeat ran and their median overrun share is < 1 %.
int largest_n_holding(const ScaleOptions& o, const json& rows, int rate, const std::string& variant) {
  int best = 0;
  for (const int n : o.agents) {
    const auto runs = rows_of(rows, variant, rate, n);
    std::vector<double> pct;
    bool all_ran = !runs.empty();
    for (const json* r : runs) {
      all_ran = all_ran && (*r)["ok"].get<bool>() && (*r)["overrun_pct"].is_number();
      if ((*r)["overrun_pct"].is_number()) pct.push_back((*r)["overrun_pct"].get<double>());
    }
    if (!all_ran || !(median_of(pct) < 1.0)) break;
    best = n;
  }
  return best;
}

/// One row per (variant, rate, N): the median over repeats of the figures that decide N.
json medians(const ScaleOptions& o, const std::vector<ScaleVariant>& variants, const json& rows) {
  json out = json::array();
  for (const auto& v : variants) {
    for (const int rate : o.rates) {
      for (const int n : o.agents) {
        const auto runs = rows_of(rows, v.name, rate, n);
        if (runs.empty()) continue;
        auto med = [&](auto... keys) {
          std::vector<double> xs;
          for (const json* r : runs) xs.push_back(get(*r, keys...));
          return num(median_of(xs));
        };
        std::vector<double> pct;
        for (const json* r : runs) pct.push_back(get(*r, "overrun_pct"));
        std::sort(pct.begin(), pct.end());
        out.push_back({{"variant", v.name},
                       {"rate_hz", rate},
                       {"agents", n},
                       {"repeats", runs.size()},
                       {"overrun_pct", med("overrun_pct")},
                       {"overrun_pct_each", pct},
                       {"cpu_pct_per_agent", med("cpu_pct_per_agent", "median")},
                       {"coordinator_cpu_pct", med("coordinator_cpu_pct")},
                       {"peer_age_p50_us", med("peer_age_us", "p50")},
                       {"peer_age_p99_us", med("peer_age_us", "p99")},
                       {"lost_pct", med("lost_pct")},
                       {"discovery_ms", med("discovery_ms")},
                       {"wakeups_per_step", med("per_step", "wakeups")},
                       {"switches_per_step", med("per_step", "switches")},
                       {"control_wakeups_per_step", med("per_step", "control_wakeups")},
                       {"samples_not_coupled", med("samples_not_coupled")},
                       // What a slower state or q_d stream costs in fidelity, beside what it saves.
                       {"max_final_sync_error", med("max_final_sync_error")},
                       {"max_final_tracking_error", med("max_final_tracking_error")}});
      }
    }
  }
  return out;
}

void write_csv(const fs::path& file, const json& rows) {
  std::ofstream csv(file);
  // New columns go at the end: scripts read the first twelve by position.
  csv << "agents,rate_hz,ok,steps,overruns,overrun_pct,discovery_ms,peer_age_p50_us,peer_age_p99_us,cpu_pct_per_agent,"
         "samples_lost,lost_pct,variant,fifo_priority,topology,state_layout,wakeups_per_step,desired_hz,coordinator_cpu_pct,"
         "state_hz,max_final_sync_error\n";
  auto f = [](const json& j) { return j.is_number() ? fmt::format("{:.3f}", j.get<double>()) : std::string("nan"); };
  auto sync = [](const json& j) { return j.is_number() ? fmt::format("{:.3e}", j.get<double>()) : std::string("nan"); };
  for (const auto& r : rows) {
    const bool full = r.contains("peer_age_us");
    csv << r["agents"] << ',' << r["rate_hz"] << ',' << r["ok"] << ',' << f(r.value("steps", json())) << ','
        << f(r.value("overruns", json())) << ',' << f(r.value("overrun_pct", json())) << ','
        << f(r.value("discovery_ms", json())) << ',' << (full ? f(r["peer_age_us"]["p50"]) : "nan") << ','
        << (full ? f(r["peer_age_us"]["p99"]) : "nan") << ',' << (full ? f(r["cpu_pct_per_agent"]["median"]) : "nan")
        << ',' << f(r.value("samples_lost", json())) << ',' << f(r.value("lost_pct", json())) << ','
        << r["variant"].get<std::string>() << ',' << r["fifo_priority"] << ',' << r["topology"].get<std::string>() << ','
        << r["state_layout"].get<std::string>() << ',' << (full ? f(r["per_step"]["wakeups"]) : "nan") << ','
        << f(r.value("desired_hz", json())) << ',' << f(r.value("coordinator_cpu_pct", json())) << ','
        << f(r.value("state_hz", json())) << ',' << sync(r.value("max_final_sync_error", json())) << '\n';
  }
}

}  // namespace

int run_scale(const ScaleOptions& o) {
  for (const int n : o.agents) {
    if (n < 2 || n > 60) throw std::invalid_argument("scale: --n: each in [2, 60]");
  }
  for (const int r : o.rates) {
    if (r < 1 || r > 10000) throw std::invalid_argument("scale: --rates: each in [1, 10000] Hz");
  }
  if (o.fifo_priority < 0 || o.fifo_priority > 99) throw std::invalid_argument("scale: --fifo-priority: 0..99");
  if (o.repeats < 1 || o.repeats > 100) throw std::invalid_argument("scale: --repeats: 1..100");
  if (o.topology != "all-to-all" && o.topology != "ring" && o.topology != "star") {
    throw std::invalid_argument("scale: --topology: '" + o.topology + "' (all-to-all | ring | star)");
  }
  std::vector<ScaleVariant> variants;
  if (o.variants.empty()) {
    std::string name = o.middleware + (o.middleware == "fastdds" && o.transports != "udp" ? "+" + o.transports : "");
    if (o.fifo_priority > 0) name += "+fifo=" + std::to_string(o.fifo_priority);
    variants.push_back({name, o.middleware, o.transports, o.fifo_priority, "per_robot"});
  }
  for (const auto& spec : o.variants) {
    variants.push_back(parse_scale_variant(spec, o.fifo_priority));
    for (std::size_t i = 0; i + 1 < variants.size(); ++i) {
      if (variants[i].name == spec) throw std::invalid_argument("scale: --variants: '" + spec + "' given twice");
    }
  }
  const bool several = variants.size() > 1;
  fs::create_directories(o.out);
  install_stop_signals();
  const std::int64_t t0 = agent::steady_now();

  // What a lone sleeping thread gets from this machine, per rate and scheduling policy in use:
  // the overruns no DDS tuning can remove.
  json floor = json::object();
  std::set<int> priorities;
  for (const auto& v : variants) priorities.insert(v.fifo_priority);
  for (const int rate : o.rates) {
    for (const int prio : priorities) {
      if (g_stop_requested) break;
      json f = measure_scheduling_floor(rate, o.duration_s, prio);
      const std::string policy = prio > 0 ? "fifo=" + std::to_string(prio) : "other";
      spdlog::info("scale: floor at {} Hz ({}): overruns {} %, wake-up lateness p50/p99/max {}/{}/{} us", rate, policy,
                   f["overrun_pct"].dump(), f["wakeup_lateness_us"]["p50"].dump(), f["wakeup_lateness_us"]["p99"].dump(),
                   f["wakeup_lateness_us"]["max"].dump());
      floor[std::to_string(rate)][policy] = std::move(f);
    }
  }

  json rows = json::array();
  int index = 0;
  const std::size_t total = o.rates.size() * o.agents.size() * variants.size() * static_cast<std::size_t>(o.repeats);
  for (const int rate : o.rates) {
    for (const int n : o.agents) {
      // Variants interleaved at each point: a machine that gets busier during the run affects all alike.
      for (int rep = 0; rep < o.repeats; ++rep) {
        for (const auto& v : variants) {
          if (g_stop_requested) break;
          spdlog::info("scale: [{}/{}] N = {} at {} Hz, {}{}, {} s", index + 1, total, n, rate, v.name,
                       o.repeats > 1 ? fmt::format(", repeat {}", rep + 1) : "", o.duration_s);
          json r = run_point(o, v, several, n, rate, rep, index++);
          spdlog::info("scale: N = {:2d} {:5d} Hz {}: overruns {} %, discovery {} ms, peer age p50/p99 {}/{} us, cpu/agent {} %, "
                       "coordinator {} %, lost {} %",
                       n, rate, v.name, r.value("overrun_pct", json()).dump(), r.value("discovery_ms", json()).dump(),
                       r.contains("peer_age_us") ? r["peer_age_us"]["p50"].dump() : "-",
                       r.contains("peer_age_us") ? r["peer_age_us"]["p99"].dump() : "-",
                       r.contains("cpu_pct_per_agent") ? r["cpu_pct_per_agent"]["median"].dump() : "-",
                       r.value("coordinator_cpu_pct", json()).dump(), r.value("lost_pct", json()).dump());
          rows.push_back(std::move(r));
        }
      }
    }
  }
  json by_variant = json::object();
  for (const auto& v : variants) {
    for (const int rate : o.rates) by_variant[v.name][std::to_string(rate)] = largest_n_holding(o, rows, rate, v.name);
  }
  const json holds = by_variant[variants.front().name];  // the first variant: the baseline
  json variants_json = json::array();
  for (const auto& v : variants) {
    variants_json.push_back({{"name", v.name}, {"middleware", v.middleware}, {"transports", v.transports},
                             {"fifo_priority", v.fifo_priority}, {"state_layout", v.state_layout}});
  }
  const json summary = {{"tool", "robosync scale"},
                        {"command", o.command_line},
                        {"duration_s", o.duration_s},
                        {"topology", o.topology},
                        {"middleware", variants.front().middleware},
                        {"transports", variants.front().transports},
                        {"domain", o.domain},
                        {"cores", std::thread::hardware_concurrency()},
                        {"wall_s", static_cast<double>(agent::steady_now() - t0) * 1e-9},
                        {"variants", variants_json},
                        {"scheduling_floor", floor},
                        {"repeats", o.repeats},
                        {"points", rows},
                        {"medians", medians(o, variants, rows)},
                        {"largest_n_under_1pct_overruns", holds},
                        {"largest_n_under_1pct_overruns_by_variant", by_variant}};
  std::ofstream(o.out / "summary.json") << summary.dump(2) << '\n';
  write_csv(o.out / "scale.csv", rows);
  write_plots(o, variants, rows);
  for (const auto& [name, per_rate] : by_variant.items()) {
    for (const auto& [rate, n] : per_rate.items()) {
      spdlog::info("scale: largest N at {} Hz with < 1 % overruns{}: {}", rate, several ? " (" + name + ")" : "", n.dump());
    }
  }
  if (g_stop_requested) return 130;
  for (const auto& r : rows) {
    if (!r["ok"].get<bool>()) return 1;
  }
  return 0;
}

}  // namespace robosync::lab
