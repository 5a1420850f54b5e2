#include "robosync/swarm/run_outputs.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "robosync/agent/agent.hpp"
#include "robosync/plot/plot.hpp"
#include "robosync/swarm/measure.hpp"

namespace robosync::swarm {

using namespace plot;

nlohmann::json agent_counters_json(const agent::AgentCounters& c) {
  return {{"dropped",
           {{"nonfinite", c.dropped_nonfinite},
            {"dimension", c.dropped_dimension},
            {"wrong_id", c.dropped_wrong_id},
            {"future", c.dropped_future},
            {"backwards", c.dropped_backwards},
            {"out_of_range", c.dropped_out_of_range},
            {"stale", c.dropped_stale}}},
          {"samples_accepted", c.samples_accepted},
          {"stale_peer_steps", c.stale_peer_steps},
          {"peers_lost", c.peers_lost},
          {"peers_joined", c.peers_joined},
          {"peers_restarted", c.peers_restarted},
          {"desired_fallbacks", c.desired_fallbacks},
          {"desired_missing", c.desired_missing},
          {"controller_faults", c.controller_faults},
          {"hold_faults", c.hold_faults}};
}

nlohmann::json safe_stop_json(const agent::SafeStop& s, transport::TimeNs run_start) {
  if (!s.tripped()) return {{"tripped", false}};
  nlohmann::json j = {{"tripped", true},
                      {"reason", agent::to_string(s.reason)},
                      {"t", transport::to_seconds(s.time - run_start)},
                      {"step", s.step}};
  if (s.joint >= 0) {
    j["joint"] = s.joint + 1;  // as the CSV columns count them: q1, q2, ...
    j["value"] = s.value;
    j["limit"] = s.limit;
  }
  return j;
}

nlohmann::json peer_age_summary_json(double min_s, double mean_s, double max_s, std::uint64_t count) {
  return {{"min", finite_or_null(1e6 * min_s)}, {"mean", finite_or_null(1e6 * mean_s)}, {"max", finite_or_null(1e6 * max_s)},
          {"count", count}};
}

std::string describe(const agent::SafeStop& s, transport::TimeNs run_start) {
  std::string out = fmt::format("safe stop at t = {:.3f} s: {}", transport::to_seconds(s.time - run_start), agent::to_string(s.reason));
  if (s.joint >= 0) {
    out += fmt::format(" (joint {}: {} {:.6g} beyond {:.6g})", s.joint + 1,
                       s.reason == agent::SafeStopReason::VelocityLimit ? "qd" : "q", s.value, s.limit);
  }
  return out;
}

namespace {
constexpr const char* kColumns[] = {"q", "dq", "ddq", "qdes", "qref", "tau"};
constexpr const char* kTaskColumns[] = {"x", "xdes", "xref"};
}  // namespace

// Inline (robosync sim: one file per robot, written by the loop itself) needs no slack for a slow
// disk, only writes large enough to amortize the syscall; a background writer keeps 256 KiB, about
// a second of rows at 1 kHz, for the disk to catch up.
StateCsv::StateCsv(const std::filesystem::path& file, int joints, int task_dim, LogWriter::Mode mode)
    : out_(file, mode, mode == LogWriter::Mode::Inline ? 64 * 1024 : 256 * 1024), task_dim_(task_dim) {
  std::string header = "t";
  for (const char* col : kColumns) {
    for (int j = 1; j <= joints; ++j) header += fmt::format(",{}{}", col, j);
  }
  for (const char* col : kTaskColumns) {
    for (int j = 1; j <= task_dim; ++j) header += fmt::format(",{}{}", col, j);
  }
  header += ",sync_error,tracking_error,seq\n";
  out_.append(header, false);
  line_.reserve(4096);
}

void StateCsv::row(double t, const Vector& q, const Vector& qd, const Vector& qdd, const Vector& desired,
                   const Vector& reference, const Vector& tau, const Vector& position, double sync_error,
                   double tracking_error, std::int64_t seq) noexcept {
  line_.clear();
  fmt::appender out(line_);
  fmt::format_to(out, "{:.6f}", t);
  // The shortest text that reads back as the same double (fmt's default, Dragonbox): exact like
  // the 17 significant digits written before, at a fraction of their cost.
  auto put = [&](const Vector& v) {
    for (Eigen::Index j = 0; j < v.size(); ++j) fmt::format_to(out, ",{}", v[j]);
  };
  auto nan = [&](Eigen::Index n) {
    for (Eigen::Index j = 0; j < n; ++j) fmt::format_to(out, ",nan");
  };
  put(q);
  put(qd);
  put(qdd);
  if (task_dim_ > 0) {
    nan(q.size());
    nan(q.size());
  } else {
    put(desired);
    put(reference);
  }
  put(tau);
  if (task_dim_ > 0) {
    put(position);
    put(desired);
    put(reference);
  }
  fmt::format_to(out, ",{},{},{}\n", sync_error, tracking_error, seq);
  out_.append(std::string_view(line_.data(), line_.size()));
}

nlohmann::json StateCsv::health_json() const {
  const auto h = out_.health();
  return {{"file", out_.path().filename().string()},
          {"rows_written", h.rows_written},
          {"rows_lost", h.rows_lost},
          {"error", h.first_errno == 0 ? nlohmann::json(nullptr) : nlohmann::json(h.first_error)}};
}

StateLog read_state_csv(const std::filesystem::path& file, int joints) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  const auto n = static_cast<std::size_t>(joints);
  std::string line;
  std::getline(in, line);
  if (line.rfind("t,q1", 0) != 0) throw std::runtime_error(file.string() + ":1: not a robosync state CSV header");
  // The x columns follow tau: present exactly when the header names x1.
  const bool task = line.find(",x1,") != std::string::npos;
  const std::size_t task_dim = task ? 2 : 0;
  // Logs written before the seq column existed have none: read both.
  const bool has_seq = line.size() >= 4 && line.compare(line.size() - 4, 4, ",seq") == 0;
  const std::size_t cols = 1 + 6 * n + 3 * task_dim + 2 + (has_seq ? 1 : 0);
  const std::size_t errors = 1 + 6 * n + 3 * task_dim;  // sync_error, then tracking_error
  StateLog log;
  std::vector<double> v;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    v.clear();
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::strtod(cell.c_str(), nullptr));
    if (v.size() != cols) {
      throw std::runtime_error(fmt::format("{}:{}: {} columns, expected {}", file.string(), line_no, v.size(), cols));
    }
    log.t.push_back(v[0]);
    log.q.push_back(Eigen::Map<const Vector>(v.data() + 1, joints));
    log.qdes.push_back(Eigen::Map<const Vector>(v.data() + 1 + 3 * n, joints));
    if (task) {
      const auto dim = static_cast<Eigen::Index>(task_dim);
      log.x.push_back(Eigen::Map<const Vector>(v.data() + 1 + 6 * n, dim));
      log.xdes.push_back(Eigen::Map<const Vector>(v.data() + 1 + 6 * n + task_dim, dim));
    }
    log.sync_error.push_back(v[errors]);
    log.tracking_error.push_back(v[errors + 1]);
    if (has_seq) log.seq.push_back(static_cast<std::int64_t>(v[errors + 2]));
  }
  return log;
}

void write_error_plot(const std::vector<ErrorSeries>& series, const std::filesystem::path& png, const std::string& units) {
  const std::string y = units == "m" ? "x" : "q";
  Panel sync{"synchronization error (max over the robot's edges of |" + y + "_i - " + y + "_j|)", "t [s]", units, false, true, {}};
  Panel track{"tracking error |" + y + "_i - " + y + "_d|", "t [s]", units, false, true, {}};
  // A log axis cannot show an exact 0 (identical arms become bit-identical): floor it at 1e-16.
  auto floored = [](std::vector<double> v) {
    for (auto& x : v) x = std::max(x, 1e-16);
    return v;
  };
  for (const auto& s : series) {
    sync.series.push_back({s.id, s.t, floored(s.sync), "lines"});
    track.series.push_back({s.id, s.t, floored(s.tracking), "lines"});
  }
  write_png({sync, track}, png);
}

}  // namespace robosync::swarm
