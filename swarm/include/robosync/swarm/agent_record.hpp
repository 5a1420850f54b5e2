#pragma once

// DIR/<id>.rec: one agent's record (docs/record.md), and `robosync replay`, which runs that
// agent's step again from it.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "robosync/record/record_reader.hpp"
#include "robosync/record/recorder.hpp"
#include "robosync/swarm/log_writer.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::swarm {

/// The record's header for robot `me` of `spec` ("agent" or "sim" as `mode`).
[[nodiscard]] record::RecordHeader record_header(const SwarmSpec& spec, int me, const std::string& mode,
                                                 const std::vector<std::string>& peer_ids);

/// A Recorder whose frames go to a file through a LogWriter: from a writer thread in
/// robosync-agent (Background), so the loop never waits for the disk; a full or failing disk
/// loses frames (counted; the record then ends at the first lost step) and never the loop.
class AgentRecordFile {
 public:
  /// Creates `file` and writes the header. Throws std::runtime_error naming the file when it
  /// cannot be created.
  AgentRecordFile(const std::filesystem::path& file, const transport::Clock& clock, transport::Transport& net,
                  record::RecordHeader header, LogWriter::Mode mode);
  /// What the Agent must be given instead of the real clock and transport.
  [[nodiscard]] const transport::Clock& clock() const noexcept { return recorder_.clock(); }
  [[nodiscard]] transport::Transport& transport() noexcept { return recorder_.transport(); }

  void start(const record::RecordStart& start);
  void begin_step(std::int64_t step, transport::TimeNs run_time, const agent::Measurement& m) noexcept {
    recorder_.begin_step(step, run_time, m);
  }
  void end_step() noexcept;
  /// Hands the frames so far to the writer (never blocks in Background mode).
  void flush() noexcept { out_.flush(); }
  /// The end frame, the rest of the frames, the writer stopped: the end of a run.
  void close(std::uint64_t steps) noexcept;
  /// "record": {"file", "frames_written", "frames_lost", "error"} for a run's JSON.
  [[nodiscard]] nlohmann::json health_json() const;

 private:
  record::Recorder recorder_;
  std::string opening_;  // the magic and the header frame, encoded once: they size the chunk and go first
  LogWriter out_;
  bool closed_ = false;
};

struct ReplayOptions {
  std::filesystem::path out_dir;
  /// A swarm file to replay into instead of the record's own (a what-if): its controller and
  /// gains decide, the arm follows their commands in simulation from the recorded initial
  /// state, and the peers' and coordinator's samples stay as recorded.
  std::filesystem::path swarm_file;
  /// Called about every 10 % of the record's steps with (steps done, steps expected).
  std::function<void(std::uint64_t, std::uint64_t)> progress;
};

struct ReplayResult {
  std::filesystem::path record;
  std::string robot;
  std::string mode;  ///< the record's: "agent" or "sim"
  bool what_if = false;
  std::uint64_t steps = 0;
  record::RecordReader::Ending ending = record::RecordReader::Ending::None;
  std::string ending_text;
  std::filesystem::path csv, json;
  std::string units;  ///< of the errors: "rad" (joint space) or "m" (task space)
  int joints = 0;     ///< the arm's (the CSV's q columns)
  std::vector<std::string> unrecorded_peers;  ///< what-if: peers the record never heard from
  /// Steps that read the clock more often than the recorded ones did (a changed step).
  std::uint64_t extra_clock_readings = 0;
  /// A sim record of an arm whose measurement sim delayed (hardware ros2_control): its CSV's q,
  /// q̇, q̈ are the arm's true state, the step's measurement was the delayed one.
  bool logged_truth = false;
};

/// Runs the agent of `record` again, offline, as fast as the CPU allows, writing <id>.csv and
/// <id>.json to options.out_dir. Throws record::RecordError (a bad record) or std::runtime_error
/// / SwarmFileError (a swarm file that does not fit it) with what is wrong.
ReplayResult replay_record(const std::filesystem::path& record, const ReplayOptions& options);

struct ReplayCheck {
  bool identical = false;
  std::string first_difference;  ///< empty when identical: "step 812 (t = 0.812 s), q2: ..."
  std::uint64_t rows_compared = 0;
  std::vector<std::string> notes;  ///< what was not compared, and why
};

/// DIR/summary.json and DIR/errors.png of a replay (so `robosync report DIR` shows it): the
/// sync and tracking errors of the recorded run (`recorded_csv`) and of the replay, side by
/// side, as "<id> (recorded)" and "<id> (replay)" or "(what-if)".
void write_replay_summary(const ReplayResult& replay, const std::filesystem::path& recorded_csv, bool plots);

/// A file beside a record: `<dir>/<name><extension>` for `<dir>/<name>.rec` (the recorded run's
/// CSV and JSON; a restarted agent's earlier incarnation is `<id>.<n>.*`, docs/hardening.md).
[[nodiscard]] std::filesystem::path beside_record(const std::filesystem::path& record, const std::string& extension);

/// Compares a replay's outputs with the recorded run's, which sit beside the record: <id>.csv,
/// and <id>.json (robosync-agent) or summary.json (sim). Throws std::runtime_error when the
/// recorded run's CSV is missing or not this robot's.
ReplayCheck check_replay(const ReplayResult& replay);

}  // namespace robosync::swarm
