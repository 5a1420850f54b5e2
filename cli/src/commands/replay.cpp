// robosync replay REC --out DIR [--check] [--swarm OTHER.yaml]: one agent's step again from its
// record (docs/record.md); REC may be a run folder, and then every record in it is replayed.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <iostream>
#include <vector>
#include <memory>

#include "commands.hpp"
#include "robosync/swarm/agent_record.hpp"

namespace robosync::cli::commands {

namespace {

struct ReplayArgs {
  std::string record;
  std::string out;
  std::string swarm;
  bool check = false;
  bool quiet = false;
  bool no_plots = false;
};

/// One record into `out`: 0, 1 (--check found a difference) or 2 (refused).
int replay_one(const ReplayArgs& a, const std::filesystem::path& record, const std::filesystem::path& out) {
  swarm::ReplayOptions opt;
  opt.out_dir = out;
  opt.swarm_file = a.swarm;
  if (!a.quiet) {
    opt.progress = [](std::uint64_t done, std::uint64_t total) {
      spdlog::info("replay: {:3.0f} %  {} of {} steps", 100.0 * static_cast<double>(done) / static_cast<double>(std::max<std::uint64_t>(total, 1)), done, total);
    };
  }
  swarm::ReplayResult r;
  try {
    r = swarm::replay_record(record, opt);
  } catch (const record::RecordError& e) {
    spdlog::error("replay: {}", e.what());
    return 2;
  }
  const bool whole = r.ending == record::RecordReader::Ending::End;
  spdlog::info("replay: {} ({} record{}): {} steps replayed; the record ends with {}", r.robot, r.mode,
               r.what_if ? ", into " + a.swarm : "", r.steps, r.ending_text);
  if (!whole) spdlog::warn("replay: the record is not whole ({}): replayed up to its last complete step", r.ending_text);
  if (r.extra_clock_readings > 0) {
    spdlog::warn("replay: {} clock readings more than the recorded steps took: this step is not the recorded one",
                 r.extra_clock_readings);
  }
  // Beside the recorded run, for `robosync report`. sim logs the swarm's true errors, the replay
  // the agent's own view: a what-if of a sim record is set beside a plain replay of it, so both
  // rows are the agent's view.
  auto recorded_csv = swarm::beside_record(r.record, ".csv");
  if (r.what_if && r.mode == "sim") {
    swarm::ReplayOptions plain;
    plain.out_dir = out / "recorded";
    recorded_csv = swarm::replay_record(record, plain).csv;
  }
  if (std::filesystem::exists(recorded_csv)) {
    swarm::write_replay_summary(r, recorded_csv, !a.no_plots);
  } else {
    spdlog::warn("replay: {} is missing: no summary.json beside the replay to compare it with", recorded_csv.string());
  }
  std::cout << "results: " << std::filesystem::absolute(out).string() << " (" << r.csv.filename().string() << ", "
            << r.json.filename().string() << ", summary.json" << (a.no_plots ? "" : ", errors.png") << ")\n";
  if (!a.check) return 0;
  const auto c = swarm::check_replay(r);
  for (const auto& n : c.notes) spdlog::info("replay --check: {}", n);
  if (!c.identical) {
    std::cout << "check: DIFFERENT from the recorded run: " << c.first_difference << "\n";
    return 1;
  }
  std::cout << "check: identical to the recorded run (" << c.rows_compared << " CSV rows, bit for bit, and the step's JSON figures)\n";
  return 0;
}

/// A record, or a run folder: every <name>.rec in it, each into OUT/<name>/.
int run(const ReplayArgs& a) {
  if (!std::filesystem::is_directory(a.record)) return replay_one(a, a.record, a.out);
  std::vector<std::filesystem::path> records;
  for (const auto& e : std::filesystem::directory_iterator(a.record)) {
    if (e.is_regular_file() && e.path().extension() == ".rec") records.push_back(e.path());
  }
  std::sort(records.begin(), records.end());
  if (records.empty()) {
    spdlog::error("replay: no <id>.rec in {} (record: true in the swarm file writes them)", a.record);
    return 2;
  }
  int worst = 0;
  std::size_t identical = 0;
  for (const auto& rec : records) {
    int code = 2;
    try {
      code = replay_one(a, rec, std::filesystem::path(a.out) / rec.stem());
    } catch (const std::exception& e) {
      spdlog::error("replay: {}: {}", rec.string(), e.what());
    }
    identical += code == 0 ? 1 : 0;
    worst = std::max(worst, code);
  }
  std::cout << "replay: " << records.size() << " records of " << a.record << ": " << identical << " replayed"
            << (a.check ? " identical to the recorded run" : "") << ", " << records.size() - identical
            << (a.check ? " different or refused\n" : " refused\n");
  return worst;
}

}  // namespace

void add_replay(CLI::App& app, Result& result) {
  auto a = std::make_shared<ReplayArgs>();
  auto* cmd = app.add_subcommand("replay", "run one agent's step again from its record (DIR/<id>.rec), offline");
  cmd->add_option("record", a->record,
                  "an agent's record, <id>.rec (swarm file record: true), or a run folder: every <id>.rec in it")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--out", a->out, "where the replay's <id>.csv and <id>.json go (a run folder: OUT/<id>/ each)")->required();
  cmd->add_flag("--check", a->check,
                "compare with the recorded run's outputs beside the record; exit 1 and name the first differing step and field");
  cmd->add_option("--swarm", a->swarm,
                  "what-if: replay into this swarm file's controller and gains (the arm follows in simulation from the "
                  "recorded initial state; peers' samples stay as recorded)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("-q,--quiet", a->quiet, "no progress output");
  cmd->add_flag("--no-plots", a->no_plots, "do not render DIR/errors.png");
  cmd->callback([a, &result] { result.exit_code = run(*a); });
}

}  // namespace robosync::cli::commands
