#include "robosync/cli/run_outputs.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "robosync/cli/plot.hpp"

namespace robosync::cli {

namespace {
constexpr const char* kColumns[] = {"q", "dq", "ddq", "qdes", "qref", "tau"};
}

StateCsv::StateCsv(const std::filesystem::path& file, int joints) : out_(fmt::output_file(file.string())) {
  std::string header = "t";
  for (const char* col : kColumns) {
    for (int j = 1; j <= joints; ++j) header += fmt::format(",{}{}", col, j);
  }
  header += ",sync_error,tracking_error\n";
  out_.print("{}", header);
}

void StateCsv::row(double t, const Vector& q, const Vector& qd, const Vector& qdd, const Vector& qdes,
                   const Vector& qref, const Vector& tau, double sync_error, double tracking_error) {
  out_.print("{:.6f}", t);
  for (const Vector* v : {&q, &qd, &qdd, &qdes, &qref, &tau}) {
    for (Eigen::Index j = 0; j < v->size(); ++j) out_.print(",{:.17g}", (*v)[j]);
  }
  out_.print(",{:.17g},{:.17g}\n", sync_error, tracking_error);
}

StateLog read_state_csv(const std::filesystem::path& file, int joints) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  const auto n = static_cast<std::size_t>(joints);
  const std::size_t cols = 1 + 6 * n + 2;
  std::string line;
  std::getline(in, line);
  if (line.rfind("t,q1", 0) != 0) throw std::runtime_error(file.string() + ":1: not a robosync state CSV header");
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
    log.sync_error.push_back(v[cols - 2]);
    log.tracking_error.push_back(v[cols - 1]);
  }
  return log;
}

void write_error_plot(const std::vector<ErrorSeries>& series, const std::filesystem::path& png) {
  Panel sync{"synchronization error (max over the robot's edges of |q_i - q_j|)", "t [s]", "rad", false, true, {}};
  Panel track{"tracking error |q_i - q_d|", "t [s]", "rad", false, true, {}};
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
