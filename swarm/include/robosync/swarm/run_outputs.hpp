#pragma once

// The files every run writes, whether `robosync sim` (one process) or `robosync launch` (one
// process per robot): DIR/<id>.csv, DIR/errors.png; and the reader `launch` merges them with.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "robosync/swarm/log_writer.hpp"
#include "robosync/transport/messages.hpp"

namespace robosync::agent {
struct AgentCounters;
struct SafeStop;
}

namespace robosync::swarm {

using Vector = Eigen::VectorXd;

/// An agent's counters as the summary.json and <id>.json fields (the same names in `sim` and
/// `launch`): "dropped": {...}, "stale_peer_steps", "peers_lost", ... .
[[nodiscard]] nlohmann::json agent_counters_json(const agent::AgentCounters& counters);
/// "safe_stop": {"tripped": false} or {"tripped": true, "reason", "t" (s since `run_start`),
/// "step", and for a limit "joint" (1-based), "value", "limit"}.
[[nodiscard]] nlohmann::json safe_stop_json(const agent::SafeStop& stop, transport::TimeNs run_start);
/// One line for logs: "safe stop at t = 1.234 s: joint_limit (joint 2: q 1.6 beyond 1.5)".
[[nodiscard]] std::string describe(const agent::SafeStop& stop, transport::TimeNs run_start);

/// The ages of the peer samples a robot's steps used (the robot's clock at the step − the
/// sample's stamp): min, mean, max without storing them.
struct AgeStats {
  transport::TimeNs min = std::numeric_limits<transport::TimeNs>::max();
  transport::TimeNs max = std::numeric_limits<transport::TimeNs>::min();
  double sum = 0.0;
  std::uint64_t count = 0;
  void add(transport::TimeNs age) noexcept {
    min = std::min(min, age);
    max = std::max(max, age);
    sum += static_cast<double>(age);
    ++count;
  }
  /// [s]; NaN when no sample was used.
  [[nodiscard]] double min_s() const noexcept { return count > 0 ? transport::to_seconds(min) : NAN; }
  [[nodiscard]] double mean_s() const noexcept { return count > 0 ? sum / static_cast<double>(count) * 1e-9 : NAN; }
  [[nodiscard]] double max_s() const noexcept { return count > 0 ? transport::to_seconds(max) : NAN; }
};
/// summary.json's "peer_age_us": {"min", "mean", "max", "count"} from ages in seconds (null where NaN).
[[nodiscard]] nlohmann::json peer_age_summary_json(double min_s, double mean_s, double max_s, std::uint64_t count);

/// DIR/<robot id>.csv: t, then per joint q, dq, ddq, qdes, qref, tau; in a task-space swarm then
/// x1, x2, xdes1, xdes2, xref1, xref2 (end-effector, x_d, x_ri in metres; qdes and qref are
/// "nan" there: no joint-space reference exists); then sync_error and tracking_error (in the
/// coupling space's units); then seq, the control step's index in the run (consecutive rows
/// differ by log_every: a gap is a lost row). Buffered (LogWriter): rows reach the disk in chunks,
/// on flush() and at the end; `Background` writes them from a thread of their own, so a control
/// loop never waits for the disk, and a full or failing disk loses rows (counted, health())
/// instead of stopping the loop.
class StateCsv {
 public:
  /// `task_dim`: 0 for a joint-space swarm, 2 for a task-space one. Throws std::runtime_error
  /// naming the file when it cannot be created.
  StateCsv(const std::filesystem::path& file, int joints, int task_dim = 0,
           LogWriter::Mode mode = LogWriter::Mode::Inline);
  /// `desired`, `reference` and `position` are in the coupling space (Agent's StepRecord):
  /// q_d, q_ri (and q) in joint space, x_d, x_ri, x in task space. Never throws.
  void row(double t, const Vector& q, const Vector& qd, const Vector& qdd, const Vector& desired,
           const Vector& reference, const Vector& tau, const Vector& position, double sync_error,
           double tracking_error, std::int64_t seq) noexcept;
  void flush() noexcept { out_.flush(); }
  /// Writes the rest and stops the writer (the end of the run).
  void close() noexcept { out_.close(); }
  [[nodiscard]] LogWriter::Health health() const { return out_.health(); }
  /// "log": {"file", "rows_written", "rows_lost", "error"} for a run's JSON.
  [[nodiscard]] nlohmann::json health_json() const;

 private:
  LogWriter out_;
  fmt::memory_buffer line_;  // one row, formatted before it is appended whole
  int task_dim_;
};

/// A robot's CSV read back: the columns `launch` needs to recompute swarm errors.
struct StateLog {
  std::vector<double> t;
  std::vector<Vector> q;
  std::vector<Vector> qdes;  ///< NaN in a task-space CSV
  std::vector<Vector> x;     ///< task-space CSV only (else empty)
  std::vector<Vector> xdes;  ///< task-space CSV only (else empty)
  std::vector<double> sync_error;
  std::vector<double> tracking_error;
  std::vector<std::int64_t> seq;  ///< empty for a log without the seq column
  [[nodiscard]] bool task_space() const noexcept { return !x.empty(); }
};

/// Reads either layout (the header says which). Throws std::runtime_error naming the file and
/// line when it is not a robosync state CSV of a `joints`-joint arm.
[[nodiscard]] StateLog read_state_csv(const std::filesystem::path& file, int joints);

/// The logged error series of one robot, for the figure.
struct ErrorSeries {
  std::string id;
  std::vector<double> t, sync, tracking;
};

/// DIR/errors.png: sync and tracking error against time, one curve per robot, log scale.
/// `units`: "rad" (joint space: errors on q) or "m" (task space: errors on x).
void write_error_plot(const std::vector<ErrorSeries>& series, const std::filesystem::path& png,
                      const std::string& units = "rad");

}  // namespace robosync::swarm
