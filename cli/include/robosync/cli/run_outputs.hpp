#pragma once

// The files every run writes, whether `robosync sim` (one process) or `robosync launch` (one
// process per robot): DIR/<id>.csv, DIR/errors.png; and the reader `launch` merges them with.

#include <Eigen/Core>
#include <filesystem>
#include <fmt/os.h>
#include <string>
#include <vector>

namespace robosync::cli {

using Vector = Eigen::VectorXd;

/// DIR/<robot id>.csv: t, then per joint q, dq, ddq, qdes, qref, tau, then sync_error and
/// tracking_error. Buffered: rows reach the disk in blocks and on destruction.
class StateCsv {
 public:
  StateCsv(const std::filesystem::path& file, int joints);
  void row(double t, const Vector& q, const Vector& qd, const Vector& qdd, const Vector& qdes, const Vector& qref,
           const Vector& tau, double sync_error, double tracking_error);
  void flush() { out_.flush(); }

 private:
  fmt::ostream out_;
};

/// A robot's CSV read back: the columns `launch` needs to recompute swarm errors.
struct StateLog {
  std::vector<double> t;
  std::vector<Vector> q;
  std::vector<Vector> qdes;
  std::vector<double> sync_error;
  std::vector<double> tracking_error;
};

/// Throws std::runtime_error naming the file and line when it is not a robosync state CSV.
[[nodiscard]] StateLog read_state_csv(const std::filesystem::path& file, int joints);

/// The logged error series of one robot, for the figure.
struct ErrorSeries {
  std::string id;
  std::vector<double> t, sync, tracking;
};

/// DIR/errors.png: sync and tracking error against time, one curve per robot, log scale.
void write_error_plot(const std::vector<ErrorSeries>& series, const std::filesystem::path& png);

}  // namespace robosync::cli
