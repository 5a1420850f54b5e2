// robosync report: a run or experiment folder as one HTML page and one Markdown summary.
// The page is built from what the folder holds: the summary's fields (per-robot errors,
// overruns, peer age, lost peers and when; latency and scale tables), torques from the per-robot
// CSVs, and every PNG the run drew (experiments' sliding-surface, dead-band and null-space
// figures among them), embedded so the page travels alone.
#include "robosync/lab/report.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "robosync/plot/plot.hpp"

namespace robosync::lab {

using namespace plot;

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string base64(const std::string& in) {
  static constexpr char k[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const auto n = (std::uint32_t(std::uint8_t(in[i])) << 16) | (std::uint32_t(std::uint8_t(in[i + 1])) << 8) | std::uint8_t(in[i + 2]);
    out += {k[(n >> 18) & 63], k[(n >> 12) & 63], k[(n >> 6) & 63], k[n & 63]};
  }
  if (i + 1 == in.size()) {
    const auto n = std::uint32_t(std::uint8_t(in[i])) << 16;
    out += {k[(n >> 18) & 63], k[(n >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const auto n = (std::uint32_t(std::uint8_t(in[i])) << 16) | (std::uint32_t(std::uint8_t(in[i + 1])) << 8);
    out += {k[(n >> 18) & 63], k[(n >> 12) & 63], k[(n >> 6) & 63], '='};
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (const char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string cell(const json& v) {
  if (v.is_null()) return "–";
  if (v.is_number_float()) {
    const double x = v.get<double>();
    if (x != 0.0 && (std::abs(x) < 1e-3 || std::abs(x) >= 1e6)) return fmt::format("{:.3e}", x);
    return fmt::format("{:.4g}", x);
  }
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

/// A table both outputs share: a title, a header row, rows of cells.
struct Table {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

/// The value at a dotted path ("peer_age_us.p99"), null when absent.
json at(const json& j, const std::string& path) {
  const json* cur = &j;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (!cur->is_object() || !cur->contains(part)) return nullptr;
    cur = &(*cur)[part];
  }
  return *cur;
}

Table overview(const json& s) {
  Table t{"Overview", {"field", "value"}, {}};
  for (const auto& [k, v] : s.items()) {
    if (v.is_primitive()) t.rows.push_back({k, cell(v)});
  }
  return t;
}

/// sim / launch: one row per robot.
std::vector<Table> run_tables(const json& s) {
  const std::string u = s.value("units", "rad");
  Table errors{"Per robot: synchronization and tracking errors [" + u + "]",
               {"robot", "final sync", "max sync", "RMS sync", "final tracking", "max tracking", "RMS tracking"},
               {}};
  Table net{"Per robot: network and timing",
            {"robot", "middleware", "samples received", "samples lost", "peer age p50 [us]", "peer age p99 [us]",
             "peer age max [us]", "overruns", "late wake-ups", "stale peer steps", "peers lost"},
            {}};
  Table events{"Lost peers and when", {"robot", "peer", "event", "t [s]"}, {}};
  for (const auto& [id, r] : s["robots"].items()) {
    errors.rows.push_back({id, cell(at(r, "final_sync_error")), cell(at(r, "max_sync_error")), cell(at(r, "rms_sync_error")),
                           cell(at(r, "final_tracking_error")), cell(at(r, "max_tracking_error")),
                           cell(at(r, "rms_tracking_error"))});
    net.rows.push_back({id, cell(at(r, "middleware")), cell(at(r, "samples_received")), cell(at(r, "samples_lost")),
                        cell(at(r, "peer_age_us.p50")), cell(at(r, "peer_age_us.p99")), cell(at(r, "peer_age_us.max")),
                        cell(at(r, "overruns")), cell(at(r, "late_wakeups")), cell(at(r, "stale_peer_steps")),
                        cell(at(r, "peers_lost"))});
    if (r.contains("peer_events")) {
      for (const auto& e : r["peer_events"]) {
        // The first "joined" of every peer is the start of the run, not news.
        if (e.value("event", "") == "left" || e.value("t", 0.0) > 0.05) {
          events.rows.push_back({id, cell(at(e, "peer")), cell(at(e, "event")), cell(at(e, "t"))});
        }
      }
    }
  }
  if (events.rows.empty()) events.rows.push_back({"–", "no peer left the coupling during the run", "", ""});
  return {errors, net, events};
}

std::vector<Table> latency_tables(const json& s) {
  Table head{"Ratios of round-trip times at 6 joints, 1 kHz (same run)", {"comparison", "p50", "p99"}, {}};
  for (const auto& [k, v] : s.items()) {
    if (v.is_object() && v.contains("p50") && v.contains("p99")) head.rows.push_back({k, cell(v["p50"]), cell(v["p99"])});
  }
  Table cases{"Round trips per path [us]",
              {"path", "joints", "rate [Hz]", "n", "lost", "min", "p50", "p99", "p99.9", "max", "one-way p50", "one-way p99"},
              {}};
  for (const auto& c : s["cases"]) {
    const int rate = c.value("rate_hz", 0);
    cases.rows.push_back({cell(c["path"]), cell(c["joints"]), rate > 0 ? std::to_string(rate) : "max", cell(c["round_trips"]),
                          cell(c["lost"]), cell(at(c, "rtt_us.min")), cell(at(c, "rtt_us.p50")), cell(at(c, "rtt_us.p99")),
                          cell(at(c, "rtt_us.p99_9")), cell(at(c, "rtt_us.max")), cell(at(c, "oneway_us.p50")),
                          cell(at(c, "oneway_us.p99"))});
  }
  return {head, cases};
}

std::vector<Table> scale_tables(const json& s) {
  // Folders written before `--variants` existed have one unnamed variant.
  auto variant = [](const json& p) { return p.contains("variant") ? cell(p["variant"]) : std::string("-"); };
  Table t{"Per swarm size",
          {"N", "rate [Hz]", "variant", "ok", "overruns [%]", "discovery [ms]", "peer age p50 [us]", "peer age p99 [us]",
           "CPU per agent [%]", "lost [%]"},
          {}};
  for (const auto& p : s["points"]) {
    t.rows.push_back({cell(p["agents"]), cell(p["rate_hz"]), variant(p), cell(p["ok"]), cell(at(p, "overrun_pct")),
                      cell(at(p, "discovery_ms")), cell(at(p, "peer_age_us.p50")), cell(at(p, "peer_age_us.p99")),
                      cell(at(p, "cpu_pct_per_agent.median")), cell(at(p, "lost_pct"))});
  }
  Table h{"Largest N with under 1 % overruns", {"variant", "rate [Hz]", "N"}, {}};
  if (s.contains("largest_n_under_1pct_overruns_by_variant")) {
    for (const auto& [name, per_rate] : s["largest_n_under_1pct_overruns_by_variant"].items()) {
      for (const auto& [rate, n] : per_rate.items()) h.rows.push_back({name, rate, cell(n)});
    }
  } else {
    for (const auto& [rate, n] : s["largest_n_under_1pct_overruns"].items()) h.rows.push_back({"-", rate, cell(n)});
  }
  std::vector<Table> out{h};
  if (s.contains("scheduling_floor")) {
    Table f{"Machine floor: a lone thread that only sleeps to each deadline",
            {"rate [Hz]", "scheduling", "overruns [%]", "wake-up lateness p50 [us]", "p99 [us]", "max [us]"},
            {}};
    for (const auto& [rate, per_policy] : s["scheduling_floor"].items()) {
      for (const auto& [policy, m] : per_policy.items()) {
        f.rows.push_back({rate, policy, cell(at(m, "overrun_pct")), cell(at(m, "wakeup_lateness_us.p50")),
                          cell(at(m, "wakeup_lateness_us.p99")), cell(at(m, "wakeup_lateness_us.max"))});
      }
    }
    out.push_back(std::move(f));
  }
  if (s.value("repeats", 1) > 1 && s.contains("medians")) {
    Table m{"Medians over repeats (what decides N)",
            {"N", "rate [Hz]", "variant", "repeats", "overruns [%]", "overruns of each run [%]", "CPU per agent [%]",
             "peer age p99 [us]", "lost [%]"},
            {}};
    for (const auto& p : s["medians"]) {
      std::string each;
      for (const auto& x : p["overrun_pct_each"]) each += (each.empty() ? "" : " ") + cell(x);
      m.rows.push_back({cell(p["agents"]), cell(p["rate_hz"]), cell(p["variant"]), cell(p["repeats"]), cell(p["overrun_pct"]),
                        each, cell(p["cpu_pct_per_agent"]), cell(p["peer_age_p99_us"]), cell(p["lost_pct"])});
    }
    out.push_back(std::move(m));
  }
  out.push_back(std::move(t));
  return out;
}

std::vector<Table> sweep_tables(const json& s) {
  Table t{"Sweep points",
          {"value", "prediction", "leg", "ok", "stable", "max sync", "RMS sync", "max tracking", "RMS tracking",
           "final sync", "peer age p50 [us]", "lost [%]"},
          {}};
  for (const auto& p : s["points"]) {
    t.rows.push_back({cell(p["value"]), cell(p["prediction"]), cell(p["leg"]), cell(p["ok"]), cell(p["stable"]),
                      cell(at(p, "max_sync_error")), cell(at(p, "rms_sync_error")), cell(at(p, "max_tracking_error")),
                      cell(at(p, "rms_tracking_error")), cell(at(p, "final_sync_error")), cell(at(p, "peer_age_p50_us")),
                      cell(at(p, "lost_pct"))});
  }
  Table c{"How well the simulation predicts the real runs (sim / real: real divided by sim, real minus sim)",
          {"value", "prediction", "leg", "RMS sync ratio", "max sync ratio", "RMS tracking ratio", "RMS sync difference",
           "stability agrees"},
          {}};
  for (const auto& p : s["sim_vs_real"]) {
    c.rows.push_back({cell(p["value"]), cell(p["prediction"]), cell(p["leg"]), cell(at(p, "rms_sync_ratio")),
                      cell(at(p, "max_sync_ratio")), cell(at(p, "rms_tracking_ratio")), cell(at(p, "rms_sync_difference")),
                      cell(p["stable_agrees"])});
  }
  std::vector<Table> out{t, c};
  if (s.contains("legs_skipped") && s["legs_skipped"].is_object() && !s["legs_skipped"].empty()) {
    Table k{"Legs skipped", {"leg", "why"}, {}};
    for (const auto& [leg, why] : s["legs_skipped"].items()) k.rows.push_back({leg, cell(why)});
    out.push_back(std::move(k));
  }
  return out;
}

/// Arrays of flat objects in an experiment's summary (e.g. scara-deadband's "table"), flattened
/// one level ("links.0.J1").
std::vector<Table> array_tables(const json& s) {
  std::vector<Table> out;
  for (const auto& [k, v] : s.items()) {
    if (!v.is_array() || v.empty() || !v[0].is_object()) continue;
    Table t{k, {}, {}};
    std::vector<std::string> keys;
    std::function<void(const json&, const std::string&, std::vector<std::pair<std::string, json>>&)> flat =
        [&](const json& j, const std::string& prefix, std::vector<std::pair<std::string, json>>& acc) {
          for (const auto& [kk, vv] : j.items()) {
            const std::string name = prefix.empty() ? kk : prefix + "." + kk;
            if (vv.is_structured() && prefix.empty()) {
              flat(vv, name, acc);
            } else if (vv.is_primitive()) {
              acc.emplace_back(name, vv);
            }
          }
        };
    for (const auto& row : v) {
      std::vector<std::pair<std::string, json>> acc;
      flat(row, "", acc);
      for (const auto& [name, val] : acc) {
        if (std::find(keys.begin(), keys.end(), name) == keys.end()) keys.push_back(name);
      }
    }
    if (keys.size() > 16) keys.resize(16);
    t.header = keys;
    for (const auto& row : v) {
      std::vector<std::pair<std::string, json>> acc;
      flat(row, "", acc);
      std::vector<std::string> cells;
      for (const auto& key : keys) {
        auto it = std::find_if(acc.begin(), acc.end(), [&](const auto& p) { return p.first == key; });
        cells.push_back(it == acc.end() ? "" : cell(it->second));
      }
      t.rows.push_back(std::move(cells));
    }
    out.push_back(std::move(t));
  }
  return out;
}

/// τ against time for every robot with a CSV in DIR (at most 2000 points per curve).
bool torque_plot(const fs::path& dir, const json& s, const fs::path& png) {
  if (!s.contains("robots") || !s["robots"].is_object() || !gnuplot_available()) return false;
  std::vector<Panel> panels;
  for (const auto& [id, r] : s["robots"].items()) {
    std::ifstream in(dir / (id + ".csv"));
    std::string line;
    if (!in || !std::getline(in, line)) continue;
    std::vector<std::string> cols;
    std::stringstream hs(line);
    for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
    std::vector<std::size_t> tau;
    for (std::size_t i = 0; i < cols.size(); ++i) {
      if (cols[i].rfind("tau", 0) == 0) tau.push_back(i);
    }
    if (tau.empty() || cols.empty() || cols[0] != "t") continue;
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::stringstream ls(line);
      for (std::string c; std::getline(ls, c, ',');) v.push_back(std::strtod(c.c_str(), nullptr));
      if (v.size() == cols.size()) rows.push_back(std::move(v));
    }
    const std::size_t step = std::max<std::size_t>(1, rows.size() / 2000);
    Panel p{"torques of " + id, "t [s]", "tau [N m]", false, false, {}, false};
    for (const std::size_t c : tau) {
      Series ser{cols[c], {}, {}, "lines"};
      for (std::size_t i = 0; i < rows.size(); i += step) {
        ser.x.push_back(rows[i][0]);
        ser.y.push_back(rows[i][c]);
      }
      p.series.push_back(std::move(ser));
    }
    panels.push_back(std::move(p));
    if (panels.size() == 8) break;  // a page, not a wall
  }
  if (panels.empty()) return false;
  write_png(panels, png, 2, 1200, 300);
  return true;
}

std::string kind_of(const json& s) {
  if (s.contains("tool")) return s["tool"].get<std::string>();
  if (s.contains("experiment")) return "robosync experiment " + s["experiment"].get<std::string>();
  if (s.contains("mode")) return "robosync " + s["mode"].get<std::string>();
  return "run";
}

}  // namespace

ReportFiles write_report(const fs::path& dir) {
  const fs::path summary_file = dir / "summary.json";
  std::ifstream in(summary_file);
  if (!in) throw std::runtime_error("report: " + summary_file.string() + " is missing: not a robosync run folder");
  json s;
  try {
    s = json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error("report: " + summary_file.string() + " is not valid JSON: " + e.what());
  }
  const std::string kind = kind_of(s);
  std::vector<Table> tables{overview(s)};
  std::vector<Table> more;
  if (s.contains("robots") && s["robots"].is_object()) {
    more = run_tables(s);
  } else if (kind == "robosync latency") {
    more = latency_tables(s);
  } else if (kind == "robosync scale") {
    more = scale_tables(s);
  } else if (kind == "robosync sweep") {
    more = sweep_tables(s);
  } else {
    more = array_tables(s);
  }
  tables.insert(tables.end(), more.begin(), more.end());

  const fs::path torques = dir / "report_torques.png";
  fs::remove(torques);
  try {
    torque_plot(dir, s, torques);
  } catch (const std::exception& e) {
    spdlog::warn("report: no torque figure: {}", e.what());
  }
  std::vector<fs::path> pngs;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".png") pngs.push_back(e.path());
  }
  std::sort(pngs.begin(), pngs.end());

  const std::string title = fmt::format("{} — {}", kind, fs::absolute(dir).filename().string());
  std::string md = "# " + title + "\n\n";
  std::string html = "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + html_escape(title) +
                     "</title>\n<style>body{font-family:sans-serif;max-width:1250px;margin:2em auto;color:#222}"
                     "table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:3px 8px;"
                     "text-align:right}th{background:#eee}td:first-child{text-align:left}img{max-width:100%;"
                     "border:1px solid #ddd;margin:0.5em 0}</style></head><body>\n<h1>" +
                     html_escape(title) + "</h1>\n<p>Folder: <code>" + html_escape(fs::absolute(dir).string()) +
                     "</code></p>\n";
  for (const auto& t : tables) {
    md += "## " + t.title + "\n\n|";
    html += "<h2>" + html_escape(t.title) + "</h2>\n<table><tr>";
    for (const auto& h : t.header) {
      md += " " + h + " |";
      html += "<th>" + html_escape(h) + "</th>";
    }
    md += "\n|";
    for (std::size_t i = 0; i < t.header.size(); ++i) md += "---|";
    md += "\n";
    html += "</tr>\n";
    for (const auto& r : t.rows) {
      md += "|";
      html += "<tr>";
      for (const auto& c : r) {
        md += " " + c + " |";
        html += "<td>" + html_escape(c) + "</td>";
      }
      md += "\n";
      html += "</tr>\n";
    }
    md += "\n";
    html += "</table>\n";
  }
  md += "## Figures\n\n";
  html += "<h2>Figures</h2>\n";
  for (const auto& p : pngs) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream buf;
    buf << f.rdbuf();
    const std::string bytes = buf.str();
    md += "![" + p.filename().string() + "](" + p.filename().string() + ")\n\n";
    html += "<h3>" + html_escape(p.filename().string()) + "</h3>\n<img alt=\"" + html_escape(p.filename().string()) +
            "\" src=\"data:image/png;base64," + base64(bytes) + "\">\n";
  }
  if (pngs.empty()) {
    md += "(none: the run drew no figure)\n";
    html += "<p>(none: the run drew no figure)</p>\n";
  }
  html += "</body></html>\n";
  ReportFiles out{dir / "report.html", dir / "report.md"};
  for (const auto& [file, text] : {std::pair{out.html, &html}, std::pair{out.markdown, &md}}) {
    std::ofstream f(file);
    f << *text;
    if (!f) throw std::runtime_error("report: cannot write " + file.string());
  }
  return out;
}

}  // namespace robosync::lab
