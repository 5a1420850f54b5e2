// robosync sweep: one network parameter against synchronization, each point a full run in the
// simulation and over real DDS with the same per-link impairment (docs/impairment.md).
#include "robosync/lab/sweep.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "robosync/agent/realtime.hpp"
#include "robosync/swarm/measure.hpp"
#include "robosync/plot/plot.hpp"
#include "robosync/swarm/process_main.hpp"
#include "robosync/swarm/simulation.hpp"
#include "robosync/deploy/spawn.hpp"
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

/// A shell command's exit status and its output (stdout and stderr together).
std::pair<int, std::string> shell(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return {-1, "popen failed"};
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) out += buf.data();
  const int status = ::pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// One leg of one point, reduced to the sweep's figures: from the run's summary.json (sim and
/// launch write the same per-robot error keys).
json reduce_run(const fs::path& dir, double stable_below) {
  json row;
  std::ifstream in(dir / "summary.json");
  if (!in) {
    row["ok"] = false;
    row["stable"] = false;
    return row;
  }
  const json s = json::parse(in);
  double max_sync = 0, max_track = 0, final_sync = 0, final_track = 0, sq_sync = 0, sq_track = 0, lost = 0, received = 0;
  bool completed = true, finite = true;
  std::vector<double> ages;
  int robots = 0;
  for (const auto& [id, r] : s["robots"].items()) {
    ++robots;
    const double ms = get(r, "max_sync_error"), rs = get(r, "rms_sync_error");
    const double mt = get(r, "max_tracking_error"), rt = get(r, "rms_tracking_error");
    const double fs_ = get(r, "final_sync_error");
    finite = finite && std::isfinite(ms) && std::isfinite(rs) && std::isfinite(mt) && std::isfinite(rt) && std::isfinite(fs_);
    max_sync = std::max(max_sync, ms);
    max_track = std::max(max_track, mt);
    final_sync = std::max(final_sync, fs_);
    final_track = std::max(final_track, get(r, "final_tracking_error"));
    sq_sync += rs * rs;
    sq_track += rt * rt;
    lost += get(r, "samples_lost");
    received += get(r, "samples_received");
    if (r.contains("completed")) completed = completed && r["completed"].get<bool>();
    ages.push_back(get(r, "peer_age_us", "p50"));  // NaN when absent: the median skips it
  }
  const bool diverged = s.value("diverged", false) || !finite || robots == 0;
  row["ok"] = completed && robots > 0;
  row["diverged"] = diverged;
  row["stable"] = !diverged && completed && final_sync < stable_below;
  row["max_sync_error"] = num(diverged ? NAN : max_sync);
  row["rms_sync_error"] = num(diverged ? NAN : std::sqrt(sq_sync / robots));  // equal samples per robot
  row["max_tracking_error"] = num(diverged ? NAN : max_track);
  row["rms_tracking_error"] = num(diverged ? NAN : std::sqrt(sq_track / robots));
  row["final_sync_error"] = num(diverged ? NAN : final_sync);
  row["final_tracking_error"] = num(diverged ? NAN : final_track);
  row["peer_age_p50_us"] = num(median_of(ages));
  row["lost_pct"] = num(lost + received > 0 ? 100.0 * lost / (lost + received) : NAN);
  return row;
}

/// The netem leg's qdisc for the swarm's default link. netem's jitter is normal by default (a
/// uniform one needs a distribution table Debian does not ship): the same mean and spread as
/// the model's delay + U·jitter, U uniform in [0, 1), i.e. delay + jitter/2 and jitter/√12.
std::string netem_args(const transport::LinkImpairment& l) {
  return fmt::format("delay {:.3f}ms {:.3f}ms loss {:.3f}%", 1e3 * (l.delay_s + 0.5 * l.jitter_s),
                     1e3 * l.jitter_s / std::sqrt(12.0), 100.0 * l.loss);
}

struct Leg {
  std::string name;
  fs::path dir;
};

std::string value_tag(const std::string& param, double v) { return fmt::format("{}_{:g}", param, v); }

/// x on the plots: ms for times, % for loss.
double plot_x(const std::string& param, double v) { return param == "loss" ? 100.0 * v : 1e3 * v; }

void write_plots(const SweepOptions& o, const json& rows, const json& comparison) {
  if (!o.plots) return;
  if (!gnuplot_available()) {
    spdlog::warn("sweep: gnuplot (Debian's gnuplot-nox) is missing: no sweep_{}.png", o.param);
    return;
  }
  const std::string xlabel = o.param == "loss"           ? "loss on every link [%]"
                             : o.param == "clock_offset" ? "the first robot's clock ahead of the others' [ms]"
                                                         : "one-way " + o.param + " on every link [ms]";
  std::vector<std::string> variants;
  for (const auto& r : rows) {
    const std::string v = r["leg"].get<std::string>() + (r["prediction"].is_string() ? " / " + r["prediction"].get<std::string>() : "");
    if (std::find(variants.begin(), variants.end(), v) == variants.end()) variants.push_back(v);
  }
  auto panel = [&](const std::string& title, const char* key) {
    Panel p{title, xlabel, "rad (or m)", false, true, {}, false};
    for (const auto& v : variants) {
      Series s{v, {}, {}, "linespoints"};
      for (const auto& r : rows) {
        const std::string rv = r["leg"].get<std::string>() + (r["prediction"].is_string() ? " / " + r["prediction"].get<std::string>() : "");
        if (rv != v) continue;
        s.x.push_back(plot_x(o.param, r["value"].get<double>()));
        // A diverged run is a gap; so is an exact 0 on the log axis (identical arms, bit for bit).
        const double y = r[key].is_number() ? r[key].get<double>() : NAN;
        s.y.push_back(y > 0.0 ? y : NAN);
      }
      p.series.push_back(std::move(s));
    }
    return p;
  };
  std::vector<Panel> panels{panel("max synchronization error", "max_sync_error"),
                            panel("RMS synchronization error", "rms_sync_error"),
                            panel("max tracking error", "max_tracking_error"),
                            panel("RMS tracking error", "rms_tracking_error"),
                            panel("final synchronization error", "final_sync_error"),
                            panel("final tracking error", "final_tracking_error")};
  // gnuplot refuses a panel without a single point.
  std::erase_if(panels, [](const Panel& p) {
    return std::none_of(p.series.begin(), p.series.end(), [](const Series& s) {
      return std::any_of(s.y.begin(), s.y.end(), [](double y) { return std::isfinite(y); });
    });
  });
  Panel ratio{"how well sim predicts real: RMS sync error, real / sim", xlabel, "ratio", false, true, {}, false};
  std::map<std::string, Series> by;
  for (const auto& c : comparison) {
    const std::string label = c["leg"].get<std::string>() + " / sim" +
                              (c["prediction"].is_string() ? " (" + c["prediction"].get<std::string>() + ")" : "");
    auto& s = by[label];
    s.label = label;
    s.style = "linespoints";
    s.x.push_back(plot_x(o.param, c["value"].get<double>()));
    const double y = c["rms_sync_ratio"].is_number() ? c["rms_sync_ratio"].get<double>() : NAN;
    s.y.push_back(y > 0.0 ? y : NAN);
  }
  bool any_ratio = false;
  for (auto& [label, s] : by) {
    any_ratio = any_ratio || std::any_of(s.y.begin(), s.y.end(), [](double y) { return std::isfinite(y); });
    ratio.series.push_back(std::move(s));
  }
  if (any_ratio) panels.push_back(std::move(ratio));
  if (panels.empty()) return;
  write_png(panels, o.out / ("sweep_" + o.param + ".png"), 2, 1200, 360);
}

}  // namespace

std::string sweep_point_yaml(const fs::path& file, const std::string& param, double value, bool apply_to_dds,
                             const std::string& name, const std::optional<std::string>& prediction,
                             const std::optional<double>& duration_s, const std::optional<int>& domain) {
  if (param != "delay" && param != "jitter" && param != "loss" && param != "clock_offset") {
    throw std::invalid_argument("sweep: --param '" + param + "' is not one of delay, jitter, loss, clock_offset");
  }
  const SwarmSpec spec = load_swarm_file(file);  // refuse a bad file with the loader's file:line: key: reason first
  YAML::Node root = YAML::LoadFile(file.string());
  root["name"] = name;
  YAML::Node net = root["network"];
  net["apply_to_dds"] = apply_to_dds;
  if (param == "clock_offset") {
    // The first robot's clock runs `value` ahead of the others' (docs/hosts.md).
    root["clocks"][spec.robots.front().id]["offset"] = value;
  } else {
    net["default"][param] = value;
    if (net["links"].IsSequence()) {
      for (std::size_t i = 0; i < net["links"].size(); ++i) net["links"][i][param] = value;
    }
  }
  if (prediction) root["agent"]["peer_prediction"] = *prediction;
  if (duration_s) root["duration"] = *duration_s;
  if (domain) root["dds"]["domain"] = *domain;
  YAML::Emitter e;
  e << root;
  return std::string("# Generated by `robosync sweep` from ") + fs::absolute(file).string() + ": " + param + " = " +
         fmt::format("{:g}", value) + (param == "clock_offset" ? " on " + spec.robots.front().id + "'s clock" : " on every link") +
         ".\n" + e.c_str() + "\n";
}

std::optional<std::string> netem_unavailable() {
  if (::geteuid() != 0) return "not root: network namespaces and qdiscs need CAP_NET_ADMIN";
  if (!find_on_path("ip") || !find_on_path("tc")) return "`ip` or `tc` (Debian's iproute2) is not installed";
  const std::string ns = fmt::format("robosync-probe-{}", ::getpid());
  const auto [add_rc, add_out] = shell("ip netns add " + ns);
  if (add_rc != 0) return "cannot create a network namespace: " + add_out;
  (void)shell("ip netns exec " + ns + " ip link set lo up");
  const auto [rc, out] = shell("ip netns exec " + ns + " tc qdisc add dev lo root netem delay 1ms");
  (void)shell("ip netns del " + ns);
  if (rc != 0) return "this kernel has no sch_netem: `tc qdisc add ... netem` says: " + out;
  return std::nullopt;
}

int run_sweep(const SweepOptions& o) {
  if (o.values.empty()) throw std::invalid_argument("sweep: --values: at least one value");
  for (const double v : o.values) {
    const bool clock = o.param == "clock_offset";
    const bool bad = !std::isfinite(v) || (clock ? std::abs(v) > 10.0 : v < 0.0 || (o.param == "loss" ? v > 1.0 : v > 10.0));
    if (bad) {
      throw std::invalid_argument(fmt::format("sweep: --values: {:g} is out of range for {} ({})", v, o.param,
                                              o.param == "loss" ? "a probability in [0, 1]"
                                              : clock           ? "seconds in [-10, 10]"
                                                                : "seconds in [0, 10]"));
    }
  }
  if (o.param == "clock_offset") {
    for (const auto& l : o.legs) {
      if (l != "sim") {
        throw std::invalid_argument("sweep: --param clock_offset runs the sim leg only (--legs sim): a swarm file's clocks: "
                                    "is a simulation of clock errors; over DDS every process uses its host's clock "
                                    "(docs/hosts.md)");
      }
    }
  }
  for (const auto& l : o.legs) {
    if (l != "sim" && l != "dds" && l != "netem") throw std::invalid_argument("sweep: --legs: '" + l + "' is not one of sim, dds, netem");
  }
  for (const auto& p : o.predictions) {
    if (p != "none" && p != "taylor" && p != "reference" && p != "kinematic") {
      throw std::invalid_argument("sweep: prediction '" + p + "' is not one of none, taylor, reference, kinematic");
    }
  }
  fs::create_directories(o.out);
  install_stop_signals();
  const std::int64_t t0 = agent::steady_now();

  json skipped = json::object();
  bool netem = std::find(o.legs.begin(), o.legs.end(), "netem") != o.legs.end();
  if (netem) {
    if (const auto why = netem_unavailable()) {
      spdlog::warn("sweep: netem leg skipped: {}", *why);
      skipped["netem"] = *why;
      netem = false;
    }
  }
  const bool sim = std::find(o.legs.begin(), o.legs.end(), "sim") != o.legs.end();
  const bool dds = std::find(o.legs.begin(), o.legs.end(), "dds") != o.legs.end();
  std::vector<std::optional<std::string>> variants;
  for (const auto& p : o.predictions) variants.emplace_back(p);
  if (variants.empty()) variants.emplace_back(std::nullopt);

  json rows = json::array();
  int index = 0;
  const std::size_t total = o.values.size() * variants.size();
  for (const double v : o.values) {
    for (const auto& pred : variants) {
      if (g_stop_requested) break;
      const std::string tag = value_tag(o.param, v) + (pred ? "_" + *pred : "");
      const fs::path dir = o.out / tag;
      fs::create_directories(dir);
      const std::string name = fmt::format("sweep-{}-{}", ::getpid() % 100000, index);
      const fs::path file = dir / "swarm.yaml";
      std::ofstream(file) << sweep_point_yaml(o.swarm, o.param, v, true, name, pred, o.duration_s, o.domain);
      const SwarmSpec spec = load_swarm_file(file);
      spdlog::info("sweep: [{}/{}] {} = {:g}{}", ++index, total, o.param, v, pred ? ", prediction " + *pred : "");
      auto record = [&](const std::string& leg, const fs::path& run_dir, double wall, const std::string& exit) {
        json r = reduce_run(run_dir, o.stable_below);
        r["param"] = o.param;
        r["value"] = v;
        r["prediction"] = pred ? json(*pred) : json(nullptr);
        r["leg"] = leg;
        r["dir"] = fs::relative(run_dir, o.out).string();
        r["wall_s"] = wall;
        if (!exit.empty()) {
          r["exit"] = exit;  // a launch that failed is not ok, whatever it left behind
          r["ok"] = false;
        }
        spdlog::info("sweep:   {:5s} max/RMS sync {}/{}, max/RMS tracking {}/{}, peer age p50 {} us, {}", leg,
                     r["max_sync_error"].dump(), r["rms_sync_error"].dump(), r["max_tracking_error"].dump(),
                     r["rms_tracking_error"].dump(), r["peer_age_p50_us"].dump(), r["stable"].get<bool>() ? "stable" : "UNSTABLE");
        rows.push_back(std::move(r));
      };
      if (sim) {
        const auto t = agent::steady_now();
        SimOptions so;
        so.out_dir = dir / "sim";
        so.plots = false;
        (void)run_simulation(spec, so);
        record("sim", so.out_dir, static_cast<double>(agent::steady_now() - t) * 1e-9, "");
      }
      auto launch = [&](const std::string& leg, const fs::path& swarm_file, const std::vector<std::string>& prefix) {
        const fs::path run_dir = dir / leg;
        fs::create_directories(run_dir);
        fs::remove(run_dir / "summary.json");
        const auto t = agent::steady_now();
        // prefix: run it through `ip netns exec NS` (the netem leg); else robosync itself.
        std::vector<std::string> args = prefix;
        if (!prefix.empty()) args.push_back(own_exe().string());
        args.insert(args.end(), {"launch", swarm_file.string(), "--out", run_dir.string(), "--no-plots"});
        const fs::path exe = prefix.empty() ? own_exe() : find_on_path("ip").value_or("/usr/sbin/ip");
        const int status = spawn_and_wait(exe, args, run_dir / "launch.log");
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        record(leg, run_dir, static_cast<double>(agent::steady_now() - t) * 1e-9, ok ? "" : describe_exit(status));
      };
      if (dds) launch("dds", file, {});
      if (netem) {
        // The real kernel instead of the layer: the whole swarm in a namespace of its own whose
        // loopback delays and drops every packet (the default link only; per-link overrides and
        // dropouts have no place on one interface).
        const fs::path plain = dir / "swarm_netem.yaml";
        std::ofstream(plain) << sweep_point_yaml(o.swarm, o.param, v, false, name + "-netem", pred, o.duration_s, o.domain);
        const std::string ns = fmt::format("robosync-sweep-{}-{}", ::getpid(), index);
        const auto [rc, msg] = shell("ip netns add " + ns + " && ip netns exec " + ns + " ip link set lo up && ip netns exec " +
                                     ns + " tc qdisc add dev lo root netem " + netem_args(spec.network.default_link));
        if (rc == 0) {
          launch("netem", plain, {"netns", "exec", ns});
        } else {
          spdlog::error("sweep: netem leg of {} failed to set up: {}", tag, msg);
        }
        (void)shell("ip netns del " + ns);
      }
    }
  }

  // How well the simulation predicts the real runs: per point, real / sim and real − sim.
  json comparison = json::array();
  for (const auto& r : rows) {
    if (r["leg"] == "sim") continue;
    for (const auto& s : rows) {
      if (s["leg"] != "sim" || s["value"] != r["value"] || s["prediction"] != r["prediction"]) continue;
      json c = {{"value", r["value"]}, {"prediction", r["prediction"]}, {"leg", r["leg"]}};
      for (const char* k : {"rms_sync_error", "max_sync_error", "rms_tracking_error", "max_tracking_error"}) {
        const double a = get(r, k), b = get(s, k);
        const std::string base = std::string(k).substr(0, std::string(k).size() - 6);  // drop "_error"
        c[base + "_ratio"] = num(b > 0 ? a / b : NAN);
        c[base + "_difference"] = num(a - b);
      }
      c["stable_agrees"] = r["stable"] == s["stable"];
      comparison.push_back(std::move(c));
    }
  }
  auto median_of = [&](const char* key) -> double {
    std::vector<double> v;
    for (const auto& c : comparison) {
      if (c[key].is_number()) v.push_back(c[key].get<double>());
    }
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::size_t agree = 0;
  for (const auto& c : comparison) agree += c["stable_agrees"].get<bool>() ? 1 : 0;

  const json summary = {
      {"tool", "robosync sweep"},
      {"command", o.command_line},
      {"swarm", fs::absolute(o.swarm).string()},
      {"param", o.param},
      {"values", o.values},
      {"legs", o.legs},
      {"legs_skipped", skipped},
      {"predictions", o.predictions},
      {"stable_below", o.stable_below},
      {"cores", std::thread::hardware_concurrency()},
      {"wall_s", static_cast<double>(agent::steady_now() - t0) * 1e-9},
      {"points", rows},
      {"sim_vs_real", comparison},
      {"sim_vs_real_median_rms_sync_ratio", num(median_of("rms_sync_ratio"))},
      {"sim_vs_real_median_rms_tracking_ratio", num(median_of("rms_tracking_ratio"))},
      {"sim_vs_real_stability_agreement", comparison.empty() ? json(nullptr) : json(static_cast<double>(agree) / static_cast<double>(comparison.size()))},
  };
  std::ofstream(o.out / "summary.json") << summary.dump(2) << '\n';
  std::ofstream csv(o.out / "sweep.csv");
  csv << "param,value,prediction,leg,ok,stable,max_sync_error,rms_sync_error,max_tracking_error,rms_tracking_error,"
         "final_sync_error,final_tracking_error,peer_age_p50_us,lost_pct\n";
  auto f = [](const json& j) { return j.is_number() ? fmt::format("{:.6g}", j.get<double>()) : std::string("nan"); };
  for (const auto& r : rows) {
    csv << o.param << ',' << r["value"].get<double>() << ',' << (r["prediction"].is_string() ? r["prediction"].get<std::string>() : "")
        << ',' << r["leg"].get<std::string>() << ',' << r["ok"] << ',' << r["stable"] << ',' << f(r["max_sync_error"]) << ','
        << f(r["rms_sync_error"]) << ',' << f(r["max_tracking_error"]) << ',' << f(r["rms_tracking_error"]) << ','
        << f(r["final_sync_error"]) << ',' << f(r["final_tracking_error"]) << ',' << f(r["peer_age_p50_us"]) << ',' << f(r["lost_pct"]) << '\n';
  }
  write_plots(o, rows, comparison);
  if (g_stop_requested) return 130;
  for (const auto& r : rows) {
    if (!r["ok"].get<bool>()) return 1;
  }
  return 0;
}

}  // namespace robosync::lab
