#include "robosync/swarm/agent_record.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "robosync/control/metrics.hpp"
#include "robosync/plants/rigid_body_model.hpp"
#include "robosync/plot/plot.hpp"
#include "robosync/plants/simulator.hpp"
#include "robosync/record/replay_transport.hpp"
#include "robosync/swarm/measure.hpp"
#include "robosync/swarm/run_outputs.hpp"

#ifndef ROBOSYNC_VERSION
#define ROBOSYNC_VERSION "unknown"
#endif

namespace robosync::swarm {

using transport::TimeNs;

record::RecordHeader record_header(const SwarmSpec& spec, int me, const std::string& mode,
                                   const std::vector<std::string>& peer_ids) {
  const auto& robot = spec.robots.at(static_cast<std::size_t>(me));
  record::RecordHeader h;
  h.robosync_version = ROBOSYNC_VERSION;
  h.mode = mode;
  h.robot_id = robot.id;
  h.peer_ids = peer_ids;
  h.dof = robot.dof();
  h.dim = spec.dim();
  h.swarm_source = spec.source.string();
  h.swarm_text = spec.source_text;
  h.created_unix_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch()).count();
  return h;
}

namespace {

/// A background writer holds a second of frames at 1 kHz for a slow disk to catch up (a frame
/// is ~0.2-1 KiB); sim's inline writer needs only writes large enough to amortize the syscall.
std::size_t chunk_bytes(LogWriter::Mode mode, std::size_t header_bytes) {
  return std::max<std::size_t>(mode == LogWriter::Mode::Inline ? 64 * 1024 : 1024 * 1024, 2 * header_bytes);
}

std::string_view view(const std::vector<char>& v) { return {v.data(), v.size()}; }

/// What a record starts with: the magic, then the header frame.
std::string opening(const record::Recorder& r) {
  const auto header = r.header_frame();
  return std::string(record::kMagic).append(header.data(), header.size());
}

}  // namespace

AgentRecordFile::AgentRecordFile(const std::filesystem::path& file, const transport::Clock& clock,
                                 transport::Transport& net, record::RecordHeader header, LogWriter::Mode mode)
    : recorder_(clock, net, std::move(header)),
      opening_(opening(recorder_)),
      out_(file, mode, chunk_bytes(mode, opening_.size()), &record::Recorder::seal_frames) {
  // Written through at once: a record whose agent dies before its first flush still says whose it is.
  out_.append(opening_, false);
  out_.flush();
  std::string().swap(opening_);
}

void AgentRecordFile::start(const record::RecordStart& start) {
  out_.append(view(record::Recorder::start_frame(start)), false);
  out_.flush();
}

void AgentRecordFile::end_step() noexcept {
  const std::string_view frame = recorder_.end_step();
  if (!frame.empty()) out_.append(frame);
}

void AgentRecordFile::close(std::uint64_t steps) noexcept {
  if (closed_) return;
  closed_ = true;
  try {
    const auto lost = out_.health().rows_lost + recorder_.unencodable();
    out_.append(view(record::Recorder::end_frame({steps, lost})), false);
  } catch (...) {
    // Out of memory at the very end: the record stays readable, only without its end frame.
  }
  out_.close();
}

nlohmann::json AgentRecordFile::health_json() const {
  const auto h = out_.health();
  return {{"file", out_.path().filename().string()},
          {"frames_written", h.rows_written},
          {"frames_lost", h.rows_lost + recorder_.unencodable()},
          {"error", h.first_errno == 0 ? nlohmann::json(nullptr) : nlohmann::json(h.first_error)}};
}

// ---------------------------------------------------------------------------------------------
// Replay

namespace {

/// Where a sample of the peers' ages goes: the agent's distribution and sim's min/mean/max.
struct Ages {
  std::vector<double> all_ns;
  std::vector<std::vector<double>> by_peer_ns;
  AgeStats stats;
};

std::ifstream open_record(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw record::RecordError("cannot open " + path.string());
  return in;
}

}  // namespace

std::filesystem::path beside_record(const std::filesystem::path& record, const std::string& extension) {
  const auto dir = record.has_parent_path() ? record.parent_path() : std::filesystem::path(".");
  return dir / (record.stem().string() + extension);
}

ReplayResult replay_record(const std::filesystem::path& path, const ReplayOptions& options) {
  {
    std::error_code ec;
    const auto rec_dir = beside_record(path, ".rec").parent_path();
    if (std::filesystem::exists(options.out_dir) && std::filesystem::equivalent(options.out_dir, rec_dir, ec)) {
      throw std::runtime_error("replay: --out " + options.out_dir.string() +
                               " is the recorded run's folder: the replay would overwrite the outputs it is compared with");
    }
  }
  std::ifstream in = open_record(path);
  record::RecordReader reader(in, path.string());
  const auto& header = reader.header();
  const auto& start = reader.start();

  ReplayResult result;
  result.record = path;
  result.robot = header.robot_id;
  result.mode = header.mode;
  result.what_if = !options.swarm_file.empty();
  if (!result.what_if && header.swarm_text.empty()) {
    throw record::RecordError(path.string() + ": the record carries no swarm file text (its swarm was built in code): "
                              "give the swarm file with --swarm");
  }
  const SwarmSpec spec = result.what_if
                             ? load_swarm_file(options.swarm_file)
                             : load_swarm_text(header.swarm_text, path.string() + " (its copy of " + header.swarm_source + ")");
  const std::string swarm_name = result.what_if ? options.swarm_file.string() : header.swarm_source;
  if (result.what_if && !header.swarm_text.empty()) {
    try {
      const SwarmSpec recorded = load_swarm_text(header.swarm_text, header.swarm_source);
      if (recorded.name != spec.name) {
        spdlog::warn("replay: {} is swarm '{}', the record's is '{}': a what-if on another swarm's file", swarm_name,
                     spec.name, recorded.name);
      }
    } catch (const std::exception&) {
      // The record's own copy no longer loads (a robosync whose loader changed): nothing to compare.
    }
  }
  const int me = spec.index_of(header.robot_id);
  if (me < 0) {
    std::string ids;
    for (const auto& r : spec.robots) ids += (ids.empty() ? "" : ", ") + r.id;
    throw std::runtime_error(fmt::format("{} records robot '{}', which {} does not have (robots: {})", path.string(),
                                         header.robot_id, swarm_name, ids));
  }
  const RobotSpec& robot = spec.robots[static_cast<std::size_t>(me)];
  if (robot.dof() != header.dof || spec.dim() != header.dim) {
    throw std::runtime_error(fmt::format("{}: robot '{}' has {} joints and couples {} coordinates in {}; the record has {} and {}",
                                         path.string(), robot.id, robot.dof(), spec.dim(), swarm_name, header.dof, header.dim));
  }
  const int n = robot.dof();
  const int dim = spec.dim();
  result.logged_truth = header.mode == "sim" && spec.sim_measurement_delay_s(me) > 0.0;
  result.units = spec.units();
  result.joints = n;
  const auto graph = make_coupling_graph(spec);
  std::vector<std::string> peer_ids;
  std::vector<Vector> gains;
  for (const int j : graph.peers_of(me)) {
    peer_ids.push_back(spec.robots[static_cast<std::size_t>(j)].id);
    gains.push_back(*graph.gain(me, j));
  }
  TrajectorySpec traj_spec = spec.trajectory;
  if (!start.trajectory_yaml.empty()) {
    traj_spec = parse_trajectory_yaml(start.trajectory_yaml, spec.coupling.space, dim, path.string() + " (the start command's trajectory)");
  }
  agent::AgentOptions agent_options = spec.agent;
  agent_options.incarnation = start.incarnation;
  agent_options.initial_sequence = start.initial_sequence;
  agent_options.limits = robot.limits;

  record::ReplayClock clock;
  record::ReplayTransport net(robot.id, peer_ids, header.peer_ids);
  result.unrecorded_peers = net.unrecorded_peers();
  for (const auto& p : result.unrecorded_peers) {
    spdlog::warn("replay: {} couples {} to {}, which the record never heard from: it stays silent", swarm_name, robot.id, p);
  }
  agent::Agent agent(clock, net, make_tracker(robot, spec.coupling.space), gains, agent_options,
                     make_trajectory(traj_spec, dim), start.start_time);

  std::filesystem::create_directories(options.out_dir);
  result.csv = options.out_dir / (robot.id + ".csv");
  result.json = options.out_dir / (robot.id + ".json");
  StateCsv csv(result.csv, n, spec.task_space() ? dim : 0);
  const auto model = make_plant(robot.plant);
  plants::DynamicsWorkspace ws(n);
  std::unique_ptr<plants::PlantSimulator> plant;  // what-if: the arm follows the new commands

  Vector u = Vector::Zero(n), tau = Vector::Zero(n), qdd_logged = Vector::Zero(n);
  Ages ages;
  ages.by_peer_ns.resize(peer_ids.size());
  nlohmann::json peer_events = nlohmann::json::array();
  std::vector<bool> in_use(peer_ids.size(), false);
  const std::uint64_t expected = static_cast<std::uint64_t>(start.last_step - start.first_step + 1);
  const std::uint64_t progress_every = std::max<std::uint64_t>(1, expected / 10);
  record::StepFrame f;
  TimeNs last_run_time = 0;
  bool diverged = false;
  while (!diverged && reader.next(f)) {
    clock.set_frame(f);
    net.set_frame(f);
    const Vector* q = &f.q;
    const Vector* qd = &f.qd;
    const Vector* qdd = f.qdd.size() > 0 ? &f.qdd : nullptr;
    if (result.what_if) {
      if (!plant) {
        plant = std::make_unique<plants::PlantSimulator>(make_plant(robot.plant), plants::JointState{f.q, f.qd},
                                                         spec.integration_substeps);
      } else if (header.mode == "sim") {
        plant->advance(u, spec.control_period_s);
      } else {
        // As robosync-agent moves its arm: for the time that actually passed, in pieces no
        // longer than a period.
        const double dt = transport::to_seconds(f.run_time - last_run_time);
        const int pieces = std::max(1, static_cast<int>(std::ceil(dt / spec.control_period_s - 1e-9)));
        for (int i = 0; i < pieces; ++i) plant->advance(u, dt / pieces);
      }
      q = &plant->state().q;
      qd = &plant->state().qd;
      qdd = &plant->acceleration();
    }
    last_run_time = f.run_time;
    agent.step(agent::Measurement{q, qd, qdd, result.what_if ? agent::MeasurementStatus::Fresh : f.status}, u);
    ++result.steps;
    tau = model->input_gain().cwiseProduct(u);
    const auto& rec = agent.last_step();
    double sync = 0.0;
    for (std::size_t j = 0; j < agent.peer_count(); ++j) {
      const auto* qj = agent.peer_position(j);
      if (qj != nullptr) {
        sync = std::max(sync, (rec.position - *qj).norm());
        const TimeNs age = agent.peer_age(j);
        ages.by_peer_ns[j].push_back(static_cast<double>(age));
        ages.stats.add(age);
      }
      if ((qj != nullptr) != in_use[j]) {
        in_use[j] = qj != nullptr;
        peer_events.push_back({{"peer", peer_ids[j]}, {"event", in_use[j] ? "joined" : "left"}, {"t", transport::to_seconds(f.run_time)}});
      }
    }
    const double tracking = (rec.position - rec.desired_q).norm();
    if ((f.step - start.first_step) % spec.log_every == 0 || f.step == start.last_step) {
      plants::forward_dynamics(*model, *q, *qd, u, qdd_logged, ws);
      csv.row(transport::to_seconds(f.run_time), *q, *qd, qdd_logged, rec.desired_q, rec.reference_q, tau, rec.position,
              sync, tracking, f.step);
    }
    if (options.progress && (result.steps % progress_every == 0)) options.progress(result.steps, expected);
    if (plant && (!plant->state().q.allFinite() || !plant->state().qd.allFinite())) diverged = true;
  }
  csv.close();
  result.ending = diverged ? record::RecordReader::Ending::None : reader.ending();
  result.ending_text = diverged ? "the what-if arm diverged" : reader.ending_text();
  result.extra_clock_readings = clock.extra_readings();

  const auto& c = agent.counters();
  nlohmann::json out = {{"robot", robot.id}, {"run_id", start.run_id}, {"first_step", start.first_step}, {"steps", c.steps}};
  if (header.mode == "sim") {
    const AgeStats& a = ages.stats;
    out["peer_age_us"] = peer_age_summary_json(a.min_s(), a.mean_s(), a.max_s(), a.count);
  } else {
    for (const auto& v : ages.by_peer_ns) ages.all_ns.insert(ages.all_ns.end(), v.begin(), v.end());
    out["peer_age_us"] = distribution_us(ages.all_ns);
    nlohmann::json by_peer = nlohmann::json::object();
    for (std::size_t j = 0; j < peer_ids.size(); ++j) by_peer[peer_ids[j]] = distribution_us(ages.by_peer_ns[j]);
    out["peer_age_us_by_peer"] = by_peer;
    out["peer_events"] = peer_events;
  }
  out.update(agent_counters_json(c));
  out["safe_stop"] = safe_stop_json(agent.safe_stop(), start.start_time);
  out["log"] = csv.health_json();
  out["replay"] = {{"record", std::filesystem::absolute(path).lexically_normal().string()},
                   {"recorded_mode", header.mode},
                   {"recorded_with", header.robosync_version},
                   {"swarm", swarm_name},
                   {"what_if", result.what_if},
                   {"steps", result.steps},
                   {"ending", record::to_string(result.ending)},
                   {"ending_text", result.ending_text},
                   {"unrecorded_peers", result.unrecorded_peers},
                   {"extra_clock_readings", result.extra_clock_readings}};
  if (const auto failed = write_reserved(result.json, out.dump(2) + '\n'); !failed.empty()) {
    throw std::runtime_error("cannot write " + failed);
  }
  return result;
}

void write_replay_summary(const ReplayResult& replay, const std::filesystem::path& recorded_csv, bool plots) {
  std::ifstream rj(replay.json);
  const nlohmann::json replayed = nlohmann::json::parse(rj);
  nlohmann::json robots = nlohmann::json::object();
  std::vector<ErrorSeries> series;
  const std::string replayed_id = replay.robot + (replay.what_if ? " (what-if)" : " (replay)");
  for (const auto& [id, csv] : {std::pair{replay.robot + " (recorded)", recorded_csv}, std::pair{replayed_id, replay.csv}}) {
    const StateLog log = read_state_csv(csv, replay.joints);
    control::ErrorStats sync, tracking;
    for (std::size_t i = 0; i < log.t.size(); ++i) {
      sync.add(log.sync_error[i]);
      tracking.add(log.tracking_error[i]);
    }
    robots[id] = {{"final_sync_error", finite_or_null(sync.final)},   {"max_sync_error", finite_or_null(sync.max)},
                  {"rms_sync_error", finite_or_null(sync.rms())},     {"final_tracking_error", finite_or_null(tracking.final)},
                  {"max_tracking_error", finite_or_null(tracking.max)}, {"rms_tracking_error", finite_or_null(tracking.rms())},
                  {"csv", csv.string()}};
    series.push_back({id, log.t, log.sync_error, log.tracking_error});
  }
  for (const auto& [k, v] : replayed.items()) {
    if (k != "replay" && k != "log") robots[replayed_id][k] = v;
  }
  const nlohmann::json summary = {{"tool", "robosync replay"},
                                  {"record", replayed["replay"]["record"]},
                                  {"robot", replay.robot},
                                  {"recorded_mode", replay.mode},
                                  {"what_if", replay.what_if},
                                  {"swarm", replayed["replay"]["swarm"]},
                                  {"steps", replay.steps},
                                  {"ending", replayed["replay"]["ending_text"]},
                                  {"robots", robots}};
  const auto dir = replay.csv.parent_path();
  if (const auto failed = write_reserved(dir / "summary.json", summary.dump(2) + '\n'); !failed.empty()) {
    throw std::runtime_error("cannot write " + failed);
  }
  if (plots && plot::gnuplot_available()) write_error_plot(series, dir / "errors.png", replay.units);
}

// ---------------------------------------------------------------------------------------------
// Check

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

struct CsvRows {
  std::vector<std::string> columns;
  std::map<std::int64_t, std::vector<std::string>> by_seq;
};

CsvRows read_rows(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  CsvRows r;
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(file.string() + ": empty");
  r.columns = split(line);
  if (r.columns.empty() || r.columns.back() != "seq") throw std::runtime_error(file.string() + ":1: not a robosync state CSV with a seq column");
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    auto cells = split(line);
    if (cells.size() != r.columns.size()) {
      // A killed writer's last line may be cut short: the rows before it still count.
      break;
    }
    r.by_seq[std::stoll(cells.back())] = std::move(cells);
  }
  return r;
}

/// The keys of a run's JSON that the agent's step decides (the rest measure the process).
void compare_json(const nlohmann::json& recorded, const nlohmann::json& replayed, const std::vector<std::string>& keys,
                  const std::string& where, ReplayCheck& check) {
  for (const auto& k : keys) {
    if (!check.first_difference.empty()) return;
    if (!recorded.contains(k)) {
      check.notes.push_back(where + " has no \"" + k + "\": not compared");
      continue;
    }
    nlohmann::json a = recorded[k];
    const nlohmann::json& b = replayed.at(k);
    if (k == "dropped" && a.is_object() && a.contains("backwards_at_receive")) {
      // robosync-agent adds the transport's own count of backwards samples; the step's is the rest.
      a["backwards"] = a["backwards"].get<std::uint64_t>() - a["backwards_at_receive"].get<std::uint64_t>();
      for (const auto& extra : {"backwards_at_receive", "unknown_robot", "impersonating", "duplicate_id"}) a.erase(extra);
    }
    if (a != b) check.first_difference = fmt::format("{} \"{}\": recorded {}, replayed {}", where, k, a.dump(), b.dump());
  }
}

}  // namespace

ReplayCheck check_replay(const ReplayResult& replay) {
  ReplayCheck check;
  const auto original_csv = beside_record(replay.record, ".csv");
  const CsvRows a = read_rows(original_csv);
  const CsvRows b = read_rows(replay.csv);
  if (a.columns != b.columns) {
    throw std::runtime_error(fmt::format("{} has other columns than {}'s replay: not this robot's CSV", original_csv.string(), replay.robot));
  }
  // sim logs the swarm's true errors, known only to the simulator (it sees every arm); the
  // replayed agent logs its own view, as robosync-agent does.
  std::set<std::size_t> skipped;
  if (replay.mode == "sim") {
    for (std::size_t i = 0; i < a.columns.size(); ++i) {
      if (a.columns[i] == "sync_error" || a.columns[i] == "tracking_error") skipped.insert(i);
    }
    check.notes.push_back("sync_error and tracking_error not compared: sim logs the swarm's true errors, which only the simulator knows");
  }
  if (replay.logged_truth) {
    static const std::regex measured("(q|dq|ddq)[0-9]+");
    for (std::size_t i = 0; i < a.columns.size(); ++i) {
      if (std::regex_match(a.columns[i], measured)) skipped.insert(i);
    }
    check.notes.push_back("q, dq and ddq not compared: sim logs the arm's true state, its step saw it delayed "
                          "(hardware ros2_control, measurement_delay; docs/hardware.md)");
  }
  std::uint64_t missing = 0, beyond = 0;
  for (const auto& [seq, row] : a.by_seq) {
    const auto it = b.by_seq.find(seq);
    if (it == b.by_seq.end()) {
      ++(seq > (b.by_seq.empty() ? -1 : b.by_seq.rbegin()->first) ? beyond : missing);
      continue;
    }
    ++check.rows_compared;
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (skipped.count(i) != 0 || row[i] == it->second[i]) continue;
      check.first_difference = fmt::format("step {} (t = {} s), {}: recorded {}, replayed {}", seq, row[0], a.columns[i], row[i], it->second[i]);
      return check;
    }
  }
  if (beyond > 0) check.notes.push_back(fmt::format("{} rows of the recorded CSV lie past the record's last step: not compared", beyond));
  if (missing > 0) {
    check.first_difference = fmt::format("{} rows of the recorded CSV have no replayed row", missing);
    return check;
  }
  std::uint64_t extra = 0;
  for (const auto& [seq, row] : b.by_seq) extra += a.by_seq.count(seq) == 0 ? 1 : 0;
  if (extra > 0) check.notes.push_back(fmt::format("{} replayed rows are missing from the recorded CSV (rows it lost, or written after it was last flushed)", extra));

  std::ifstream rj(replay.json);
  const nlohmann::json replayed = nlohmann::json::parse(rj);
  std::vector<std::string> keys = {"steps", "safe_stop", "peer_age_us"};
  const nlohmann::json counter_keys = agent_counters_json(agent::AgentCounters{});
  for (const auto& [k, v] : counter_keys.items()) keys.push_back(k);
  if (replay.ending != record::RecordReader::Ending::End) {
    check.notes.push_back("the run's JSON not compared: the record ends before the run did (" + replay.ending_text + ")");
  } else if (replay.mode == "sim") {
    const auto file = beside_record(replay.record, ".rec").parent_path() / "summary.json";
    std::ifstream in(file);
    if (!in) {
      check.notes.push_back(file.string() + " missing: the JSON not compared");
    } else {
      const auto summary = nlohmann::json::parse(in);
      if (!summary.contains("robots") || !summary["robots"].contains(replay.robot)) {
        throw std::runtime_error(file.string() + " has no robot '" + replay.robot + "'");
      }
      // Every robot of a sim run steps as often as the run: its "steps" is the summary's own.
      nlohmann::json robot = summary["robots"][replay.robot];
      robot["steps"] = summary.value("steps", nlohmann::json(nullptr));
      compare_json(robot, replayed, keys, "summary.json robots." + replay.robot, check);
    }
  } else {
    const auto file = beside_record(replay.record, ".json");
    std::ifstream in(file);
    if (!in) {
      check.notes.push_back(file.string() + " missing (the agent did not finish): the JSON not compared");
    } else {
      const auto recorded = nlohmann::json::parse(in);
      if (recorded.value("run_id", std::uint64_t{0}) != replayed["run_id"].get<std::uint64_t>()) {
        throw std::runtime_error(fmt::format("{} is of run {}, the record of run {}", file.string(),
                                             recorded.value("run_id", std::uint64_t{0}), replayed["run_id"].get<std::uint64_t>()));
      }
      keys.insert(keys.end(), {"first_step", "peer_age_us_by_peer", "peer_events"});
      compare_json(recorded, replayed, keys, file.filename().string(), check);
    }
  }
  check.identical = check.first_difference.empty();
  return check;
}

}  // namespace robosync::swarm
