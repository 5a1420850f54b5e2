// `robosync latency`: the ping side (this process) and the echo side (`robosync latency-echo`,
// a child process) of every path, the statistics, CSV, summary.json and figures.
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "pingpong.hpp"
#include "robosync/agent/realtime.hpp"
#include "robosync/lab/latency.hpp"
#include "robosync/swarm/measure.hpp"
#include "robosync/plot/plot.hpp"
#include "robosync/swarm/process_main.hpp"
#include "robosync/deploy/spawn.hpp"

namespace robosync::lab {

using namespace swarm;
using namespace plot;
using namespace deploy;

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using latency::Arrival;
using latency::PingPong;
using latency::Sample;

constexpr std::int64_t kMs = 1'000'000;

struct Segment {
  std::uint64_t id = 0;
  int joints = 0;
  int rate = 0;
  int count = 0;
  std::vector<std::int64_t> rtt_ns;
  int lost = 0;
  double ping_cpu_s = 0.0;
  std::vector<std::int64_t> oneway_ns;  // from the echo
};

std::string rate_label(int r) { return r > 0 ? std::to_string(r) + " Hz" : "max"; }

/// Pings until the echo answers a handshake sample (discovery done on the DDS paths).
bool handshake(PingPong& p, std::int64_t timeout_ns) {
  const std::int64_t until = agent::steady_now() + timeout_ns;
  std::uint64_t k = 0;
  while (agent::steady_now() < until && !g_stop_requested) {
    p.send(Sample{0, k++, agent::steady_now(), 2});
    Arrival a;
    if (p.receive(a, 20 * kMs) && a.sample.segment == 0) return true;
  }
  return false;
}

void run_segment(PingPong& p, Segment& s, int warmup) {
  const std::int64_t period = s.rate > 0 ? 1'000'000'000LL / s.rate : 0;
  const int total = s.count + warmup;
  s.rtt_ns.reserve(static_cast<std::size_t>(s.count));
  std::int64_t next = agent::steady_now() + 5 * kMs;
  double cpu0 = 0.0;
  for (int k = 0; k < total && !g_stop_requested; ++k) {
    if (k == warmup) cpu0 = process_cpu_s();
    if (period > 0) agent::sleep_until(next);
    const std::int64_t stamp = agent::steady_now();
    p.send(Sample{s.id, static_cast<std::uint64_t>(k), stamp, s.joints});
    // A pong is due before the next ping (at a rate) or within 100 ms (flat out).
    const std::int64_t due = period > 0 ? std::max(next + period, stamp + period / 2) : stamp + 100 * kMs;
    bool got = false;
    Arrival a;
    for (std::int64_t left = due - stamp; left > 0; left = due - agent::steady_now()) {
      if (!p.receive(a, left)) break;
      if (a.sample.segment == s.id && a.sample.seq == static_cast<std::uint64_t>(k)) {
        got = true;
        break;
      }  // else a late pong of an earlier ping: keep waiting for ours
    }
    if (k >= warmup) {
      if (got) {
        s.rtt_ns.push_back(a.at_ns - stamp);
      } else {
        ++s.lost;
      }
    }
    if (period > 0) {
      next += period;
      const std::int64_t now = agent::steady_now();
      if (next < now) next = now;  // fell behind (a lost pong waited a whole period): resume now
    }
  }
  s.ping_cpu_s = process_cpu_s() - cpu0;
}

/// Runs one path: the echo process, the handshake, every segment. Returns false when the path
/// could not be measured (reported).
bool run_path(const LatencyOptions& o, const std::string& path, std::vector<Segment>& segments) {
  latency::EndpointOptions eo;
  eo.role = latency::Role::Ping;
  eo.domain = o.domain;
  eo.partition = o.partition + "-" + path;
  std::unique_ptr<PingPong> ping;
  try {
    ping = latency::make_pingpong(path, eo);
  } catch (const std::exception& e) {
    spdlog::error("latency: {}: {}", path, e.what());
    return false;
  }
  const fs::path result = o.out / ("echo-" + path + ".json");
  fs::remove(result);
  const pid_t echo = spawn(own_exe(),
                           {"latency-echo", "--path", path, "--domain", std::to_string(o.domain), "--partition",
                            eo.partition, "--udp-port", std::to_string(ping->port()), "--warmup",
                            std::to_string(o.warmup), "--result", result.string()},
                           o.out / ("echo-" + path + ".log"));
  auto stop_echo = [&] {
    ::kill(echo, SIGTERM);
    int status = 0;
    // An echo that hangs in its vendor's teardown must not hang the measurement.
    for (int i = 0; i < 100 && ::waitpid(echo, &status, WNOHANG) == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (i == 99) {
        spdlog::warn("latency: {}: the echo process did not end within 5 s of SIGTERM: killed", path);
        ::kill(echo, SIGKILL);
        ::waitpid(echo, &status, 0);
      }
    }
    return status;
  };
  const std::int64_t t0 = agent::steady_now();
  if (!handshake(*ping, 30'000 * kMs)) {
    spdlog::error("latency: {}: no answer from the echo process within 30 s (see {})", path,
                  (o.out / ("echo-" + path + ".log")).string());
    stop_echo();
    return false;
  }
  spdlog::info("latency: {}: echo answered after {:.0f} ms", path, static_cast<double>(agent::steady_now() - t0) / 1e6);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // let discovery traffic settle
  for (auto& s : segments) {
    if (g_stop_requested) break;
    run_segment(*ping, s, o.warmup);
    std::vector<std::int64_t> v = s.rtt_ns;
    const auto d = Distribution::of(v, 1e-3);
    spdlog::info("latency: {:>20}  {:2d} joints  {:>7}  rtt p50 {:7.1f} us  p99 {:7.1f} us  lost {}", path, s.joints,
                 rate_label(s.rate), d.p50, d.p99, s.lost);
  }
  const int status = stop_echo();
  std::ifstream in(result);
  if (!in) {
    spdlog::error("latency: {}: the echo process {} without its result", path, describe_exit(status));
    return false;
  }
  const json r = json::parse(in);
  for (auto& s : segments) {
    const std::string key = std::to_string(s.id);
    if (r["oneway_ns"].contains(key)) s.oneway_ns = r["oneway_ns"][key].get<std::vector<std::int64_t>>();
  }
  if (std::all_of(segments.begin(), segments.end(), [](const Segment& s) { return s.rtt_ns.empty(); })) {
    spdlog::error("latency: {}: no ping came back (see {})", path, (o.out / ("echo-" + path + ".log")).string());
    return false;
  }
  return true;
}

double ratio(const json& a, const json& b) {
  if (!a.is_number() || !b.is_number() || b.get<double>() <= 0.0) return NAN;
  return a.get<double>() / b.get<double>();
}

json num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

/// Fraction of samples at or below x, at up to ~400 points.
Series cdf(const std::string& label, std::vector<std::int64_t> v) {
  Series s{label, {}, {}, "lines"};
  std::sort(v.begin(), v.end());
  const std::size_t step = std::max<std::size_t>(1, v.size() / 400);
  for (std::size_t i = 0; i < v.size(); i += step) {
    s.x.push_back(static_cast<double>(v[i]) * 1e-3);
    s.y.push_back(static_cast<double>(i + 1) / static_cast<double>(v.size()));
  }
  if (!v.empty()) {
    s.x.push_back(static_cast<double>(v.back()) * 1e-3);
    s.y.push_back(1.0);
  }
  return s;
}

Series histogram(const std::string& label, std::vector<std::int64_t> v, double lo_us, double hi_us, int bins) {
  Series s{label, {}, {}, "steps"};
  const double w = (hi_us - lo_us) / bins;
  std::vector<double> count(static_cast<std::size_t>(bins), 0.0);
  for (const auto x : v) {
    const double us = static_cast<double>(x) * 1e-3;
    const int b = static_cast<int>((us - lo_us) / w);
    if (b >= 0 && b < bins) count[static_cast<std::size_t>(b)] += 1.0;
  }
  for (int b = 0; b < bins; ++b) {
    s.x.push_back(lo_us + w * b);
    s.y.push_back(v.empty() ? 0.0 : count[static_cast<std::size_t>(b)] / static_cast<double>(v.size()));
  }
  return s;
}

void write_plots(const LatencyOptions& o, const std::map<std::string, std::vector<Segment>>& by_path) {
  if (!o.plots || !gnuplot_available()) {
    if (o.plots) spdlog::warn("latency: gnuplot is missing: no figures (install gnuplot-nox)");
    return;
  }
  const int mid = o.joints[o.joints.size() / 2];
  auto find = [&](const std::string& path, int joints, int rate) -> const Segment* {
    auto it = by_path.find(path);
    if (it == by_path.end()) return nullptr;
    for (const auto& s : it->second) {
      if (s.joints == joints && s.rate == rate) return &s;
    }
    return nullptr;
  };
  // One figure per comparison: robosync's path on each vendor against that vendor's raw paths
  // and the UDP floor; CDF panels per rate, then histograms at each rate.
  for (const std::string vendor : {"fastdds", "cyclonedds"}) {
    std::vector<std::string> paths{"udp"};
    for (const auto& [name, segs] : by_path) {
      if (name.rfind(vendor, 0) == 0) paths.push_back(name);
    }
    paths.push_back("robosync-" + vendor);
    paths.push_back("robosync-mixed");  // what a mixed-vendor link costs against either vendor alone
    std::vector<Panel> cdfs, hists;
    for (const int rate : o.rates) {
      Panel c{"round trip, " + std::to_string(mid) + " joints, " + rate_label(rate), "round-trip time [us]",
              "fraction of round trips", true, false, {}, false};
      Panel h{"histogram, " + std::to_string(mid) + " joints, " + rate_label(rate), "round-trip time [us]",
              "fraction per bin", false, false, {}, false};
      double hi = 0.0;
      for (const auto& p : paths) {
        if (const Segment* s = find(p, mid, rate); s != nullptr && !s->rtt_ns.empty()) {
          std::vector<std::int64_t> v = s->rtt_ns;
          hi = std::max(hi, Distribution::of(v, 1e-3).p99);
        }
      }
      for (const auto& p : paths) {
        const Segment* s = find(p, mid, rate);
        if (s == nullptr || s->rtt_ns.empty()) continue;
        c.series.push_back(cdf(p, s->rtt_ns));
        h.series.push_back(histogram(p, s->rtt_ns, 0.0, std::max(10.0, 1.2 * hi), 60));
      }
      if (c.series.size() > 1) {
        cdfs.push_back(std::move(c));
        hists.push_back(std::move(h));
      }
    }
    if (cdfs.empty()) continue;
    write_png(cdfs, o.out / ("cdf_" + vendor + ".png"), static_cast<int>(std::min<std::size_t>(3, cdfs.size())), 1400, 420);
    write_png(hists, o.out / ("hist_" + vendor + ".png"), static_cast<int>(std::min<std::size_t>(3, hists.size())), 1400, 420);
  }
  // Payload size: p50 and p99 against joints at each rate, every path.
  std::vector<Panel> size_panels;
  for (const int rate : o.rates) {
    Panel p50{"p50 round trip vs joints, " + rate_label(rate), "joints", "round-trip time [us]", false, true, {}, false};
    Panel p99{"p99 round trip vs joints, " + rate_label(rate), "joints", "round-trip time [us]", false, true, {}, false};
    for (const auto& [name, segs] : by_path) {
      Series a{name, {}, {}, "linespoints"}, b{name, {}, {}, "linespoints"};
      for (const int j : o.joints) {
        if (const Segment* s = find(name, j, rate); s != nullptr && !s->rtt_ns.empty()) {
          std::vector<std::int64_t> v = s->rtt_ns;
          const auto d = Distribution::of(v, 1e-3);
          a.x.push_back(j), a.y.push_back(d.p50);
          b.x.push_back(j), b.y.push_back(d.p99);
        }
      }
      p50.series.push_back(std::move(a));
      p99.series.push_back(std::move(b));
    }
    size_panels.push_back(std::move(p50));
    size_panels.push_back(std::move(p99));
  }
  write_png(size_panels, o.out / "rtt_vs_joints.png", 2, 1200, 380);
}

}  // namespace

int run_latency(const LatencyOptions& opt) {
  LatencyOptions o = opt;
  if (o.paths.empty()) o.paths = latency::path_names();
  for (const auto& p : o.paths) {
    if (std::find(latency::path_names().begin(), latency::path_names().end(), p) == latency::path_names().end()) {
      (void)latency::make_pingpong(p, {});  // throws naming the valid ones
    }
  }
  if (o.joints.empty() || o.rates.empty()) throw std::invalid_argument("latency: --joints and --rates need a value each");
  for (const int j : o.joints) {
    if (j < 1 || j > 32) throw std::invalid_argument("latency: --joints: each in [1, 32] (the wire type's bound)");
  }
  for (const int r : o.rates) {
    if (r < 0 || r > 100000) throw std::invalid_argument("latency: --rates: each in [0, 100000] Hz (0: as fast as possible)");
  }
  fs::create_directories(o.out);
  install_stop_signals();
  const std::int64_t t0 = agent::steady_now();

  std::map<std::string, std::vector<Segment>> by_path;
  std::vector<std::string> measured;
  for (const auto& path : o.paths) {
    std::vector<Segment> segs;
    std::uint64_t id = 1;
    for (const int j : o.joints) {
      for (const int r : o.rates) {
        Segment s;
        s.id = id++;
        s.joints = j;
        s.rate = r;
        // 100 Hz is slow: a fifth of the samples (at least 50) keeps a default run short.
        s.count = r > 0 && r < 500 ? std::max(50, o.samples / 5) : o.samples;
        segs.push_back(std::move(s));
      }
    }
    spdlog::info("latency: [{}/{}] {}", measured.size() + 1, o.paths.size(), path);
    if (run_path(o, path, segs)) {
      by_path[path] = std::move(segs);
      measured.push_back(path);
    }
    if (g_stop_requested) break;
  }

  // Tables.
  json cases = json::array();
  std::ofstream csv(o.out / "latency.csv");
  csv << "path,joints,rate_hz,round_trips,lost,rtt_min_us,rtt_p50_us,rtt_p99_us,rtt_p99_9_us,rtt_max_us,"
         "oneway_p50_us,oneway_p99_us,oneway_max_us,ping_cpu_us_per_round_trip\n";
  std::ofstream samples(o.out / "rtt_samples.csv");
  samples << "path,joints,rate_hz,rtt_us\n";
  std::map<std::tuple<std::string, int, int>, json> rtt;
  for (const auto& path : measured) {
    for (const auto& s : by_path[path]) {
      std::vector<std::int64_t> v = s.rtt_ns, w = s.oneway_ns;
      const auto d = Distribution::of(v, 1e-3);
      const auto ow = Distribution::of(w, 1e-3);
      const double cpu = s.rtt_ns.empty() ? NAN : 1e6 * s.ping_cpu_s / static_cast<double>(s.rtt_ns.size() + s.lost);
      const json row = {{"path", path},       {"joints", s.joints},     {"rate_hz", s.rate},
                        {"round_trips", s.rtt_ns.size()}, {"lost", s.lost}, {"rtt_us", d.to_json()},
                        {"oneway_us", ow.to_json()}, {"ping_cpu_us_per_round_trip", num(cpu)}};
      rtt[{path, s.joints, s.rate}] = row["rtt_us"];
      cases.push_back(row);
      auto f = [](double x) { return std::isfinite(x) ? fmt::format("{:.2f}", x) : std::string("nan"); };
      csv << path << ',' << s.joints << ',' << s.rate << ',' << s.rtt_ns.size() << ',' << s.lost << ',' << f(d.min) << ','
          << f(d.p50) << ',' << f(d.p99) << ',' << f(d.p99_9) << ',' << f(d.max) << ',' << f(ow.p50) << ',' << f(ow.p99)
          << ',' << f(ow.max) << ',' << f(cpu) << '\n';
      for (const auto x : s.rtt_ns) samples << path << ',' << s.joints << ',' << s.rate << ',' << fmt::format("{:.3f}", static_cast<double>(x) * 1e-3) << '\n';
    }
  }
  // Ratios of round-trip times, same run, per joints x rate.
  const std::vector<std::tuple<std::string, std::string, std::string>> comparisons{
      // The baselines: each vendor's plain path (best effort, keep last 1, no extra QoS).
      {"robosync_vs_fastdds_plain", "robosync-fastdds", "fastdds-plain"},
      {"robosync_cyclonedds_vs_cyclonedds_plain", "robosync-cyclonedds", "cyclonedds-plain"},
      {"fastdds_state_qos_vs_plain", "fastdds-udp", "fastdds-plain"},
      {"cyclonedds_state_qos_vs_plain", "cyclonedds", "cyclonedds-plain"},
      {"fastdds_plain_vs_udp", "fastdds-plain", "udp"},
      {"cyclonedds_plain_vs_udp", "cyclonedds-plain", "udp"},
      {"robosync_vs_fastdds", "robosync-fastdds", "fastdds-udp"},
      {"robosync_vs_fastdds_thread", "robosync-fastdds", "fastdds-udp-thread"},
      {"robosync_vs_udp", "robosync-fastdds", "udp"},
      {"robosync_cyclonedds_vs_cyclonedds", "robosync-cyclonedds", "cyclonedds"},
      {"robosync_cyclonedds_vs_cyclonedds_thread", "robosync-cyclonedds", "cyclonedds-thread"},
      {"robosync_cyclonedds_vs_udp", "robosync-cyclonedds", "udp"},
      {"mixed_vs_robosync_fastdds", "robosync-mixed", "robosync-fastdds"},
      {"mixed_vs_robosync_cyclonedds", "robosync-mixed", "robosync-cyclonedds"},
      {"fastdds_vs_udp", "fastdds-udp", "udp"},
      {"cyclonedds_vs_udp", "cyclonedds", "udp"}};
  json ratios = json::array();
  json headline = json::object();
  for (const int j : o.joints) {
    for (const int r : o.rates) {
      json row = {{"joints", j}, {"rate_hz", r}};
      for (const auto& [key, a, b] : comparisons) {
        const auto ia = rtt.find({a, j, r});
        const auto ib = rtt.find({b, j, r});
        if (ia == rtt.end() || ib == rtt.end()) continue;
        row[key] = {{"p50", num(ratio(ia->second["p50"], ib->second["p50"]))},
                    {"p99", num(ratio(ia->second["p99"], ib->second["p99"]))}};
        if (j == 6 && r == 1000) headline[key] = row[key];
      }
      ratios.push_back(row);
    }
  }
  json summary = {{"tool", "robosync latency"},
                  {"command", o.command_line},
                  {"payload", "joint state: robot id, incarnation, sequence, stamp, q, qd, qdd (3 x joints doubles)"},
                  {"samples_per_segment", o.samples},
                  {"warmup", o.warmup},
                  {"domain", o.domain},
                  {"paths", measured},
                  {"paths_failed", json::array()},
                  {"joints", o.joints},
                  {"rates_hz", o.rates},
                  {"wall_s", static_cast<double>(agent::steady_now() - t0) * 1e-9},
                  {"cases", cases},
                  {"ratios", ratios}};
  for (const auto& p : o.paths) {
    if (std::find(measured.begin(), measured.end(), p) == measured.end()) summary["paths_failed"].push_back(p);
  }
  // The headline: 6 joints at 1 kHz (null when that segment was not run).
  for (const auto& [key, a, b] : comparisons) summary[key] = headline.contains(key) ? headline[key] : json(nullptr);
  std::ofstream(o.out / "summary.json") << summary.dump(2) << '\n';
  write_plots(o, by_path);
  spdlog::info("latency: {} paths in {:.0f} s; results in {}", measured.size(), summary["wall_s"].get<double>(), o.out.string());
  for (const char* key : {"robosync_vs_fastdds_plain", "robosync_cyclonedds_vs_cyclonedds_plain", "robosync_vs_fastdds",
                          "robosync_vs_udp", "robosync_cyclonedds_vs_udp"}) {
    if (!headline.contains(key)) continue;
    const auto& h = headline[key];
    spdlog::info("latency: 6 joints at 1 kHz, {}: p50 {} p99 {}", key, h["p50"].dump(), h["p99"].dump());
  }
  if (g_stop_requested) return 130;
  return measured.size() == o.paths.size() ? 0 : 1;
}

int run_latency_echo(const std::string& path, int domain, const std::string& partition, int udp_port,
                     const std::filesystem::path& result, int warmup) {
  install_stop_signals();
  latency::EndpointOptions eo;
  eo.role = latency::Role::Echo;
  eo.domain = domain;
  eo.partition = partition;
  eo.udp_port = udp_port;
  auto echo = latency::make_pingpong(path, eo);
  std::map<std::uint64_t, std::vector<std::int64_t>> oneway;
  Arrival a;
  while (!g_stop_requested) {
    if (!echo->receive(a, 100 * kMs)) continue;
    if (!echo->replies_itself()) echo->send(a.sample);
    if (a.sample.segment > 0 && a.sample.seq >= static_cast<std::uint64_t>(warmup)) {
      auto& v = oneway[a.sample.segment];
      if (v.capacity() == 0) v.reserve(4096);
      v.push_back(a.at_ns - a.sample.stamp_ns);
    }
  }
  json out = {{"path", path}, {"oneway_ns", json::object()}};
  for (const auto& [seg, v] : oneway) out["oneway_ns"][std::to_string(seg)] = v;
  std::ofstream(result) << out.dump() << '\n';
  return 0;
}

}  // namespace robosync::lab
