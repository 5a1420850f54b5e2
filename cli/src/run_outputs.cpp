#include "robosync/cli/run_outputs.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "robosync/agent/agent.hpp"
#include "robosync/cli/plot.hpp"

namespace robosync::cli {

nlohmann::json agent_counters_json(const agent::AgentCounters& c) {
  return {{"dropped",
           {{"nonfinite", c.dropped_nonfinite},
            {"dimension", c.dropped_dimension},
            {"wrong_id", c.dropped_wrong_id},
            {"future", c.dropped_future},
            {"backwards", c.dropped_backwards}}},
          {"samples_accepted", c.samples_accepted},
          {"stale_peer_steps", c.stale_peer_steps},
          {"peers_lost", c.peers_lost},
          {"peers_joined", c.peers_joined},
          {"peers_restarted", c.peers_restarted},
          {"desired_fallbacks", c.desired_fallbacks},
          {"desired_missing", c.desired_missing},
          {"controller_faults", c.controller_faults}};
}

namespace {
constexpr const char* kColumns[] = {"q", "dq", "ddq", "qdes", "qref", "tau"};
constexpr const char* kTaskColumns[] = {"x", "xdes", "xref"};
}  // namespace

StateCsv::StateCsv(const std::filesystem::path& file, int joints, int task_dim)
    : out_(fmt::output_file(file.string())), task_dim_(task_dim) {
  std::string header = "t";
  for (const char* col : kColumns) {
    for (int j = 1; j <= joints; ++j) header += fmt::format(",{}{}", col, j);
  }
  for (const char* col : kTaskColumns) {
    for (int j = 1; j <= task_dim; ++j) header += fmt::format(",{}{}", col, j);
  }
  header += ",sync_error,tracking_error\n";
  out_.print("{}", header);
}

void StateCsv::row(double t, const Vector& q, const Vector& qd, const Vector& qdd, const Vector& desired,
                   const Vector& reference, const Vector& tau, const Vector& position, double sync_error,
                   double tracking_error) {
  out_.print("{:.6f}", t);
  auto put = [&](const Vector& v) {
    for (Eigen::Index j = 0; j < v.size(); ++j) out_.print(",{:.17g}", v[j]);
  };
  auto nan = [&](Eigen::Index n) {
    for (Eigen::Index j = 0; j < n; ++j) out_.print(",nan");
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
  out_.print(",{:.17g},{:.17g}\n", sync_error, tracking_error);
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
  const std::size_t cols = 1 + 6 * n + 3 * task_dim + 2;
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
    log.sync_error.push_back(v[cols - 2]);
    log.tracking_error.push_back(v[cols - 1]);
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

}  // namespace robosync::cli
