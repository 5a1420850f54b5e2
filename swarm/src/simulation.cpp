#include "robosync/swarm/simulation.hpp"

#include <fmt/format.h>
#include <fmt/os.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <fstream>
#include <nlohmann/json.hpp>

#include "robosync/agent/hardware.hpp"
#include "robosync/plot/plot.hpp"
#include "robosync/swarm/agent_record.hpp"
#include "robosync/swarm/measure.hpp"
#include "robosync/swarm/run_outputs.hpp"
#include "robosync/plants/simulator.hpp"
#include <spdlog/spdlog.h>

namespace robosync::swarm {

using namespace plot;

namespace {

using transport::TimeNs;

/// A robot's clock under `clocks:` (docs/hosts.md): true time t read as t + offset + drift·t.
class SkewedClock final : public transport::Clock {
 public:
  SkewedClock(const transport::Clock& truth, const ClockSpec& c)
      : truth_(truth), offset_(transport::from_seconds(c.offset_s)), drift_(c.drift_ppm * 1e-6) {}
  [[nodiscard]] TimeNs now() const noexcept override {
    const TimeNs t = truth_.now();
    return t + offset_ + static_cast<TimeNs>(std::llround(drift_ * static_cast<double>(t)));
  }

 private:
  const transport::Clock& truth_;
  TimeNs offset_;
  double drift_;
};

struct RobotRuntime {
  std::unique_ptr<SkewedClock> clock;
  AgeStats ages;
  std::unique_ptr<transport::Transport> endpoint;
  std::unique_ptr<AgentRecordFile> record;  // `record:`: between the agent and its clock and endpoint
  std::unique_ptr<plants::PlantSimulator> plant;
  /// hardware ros2_control: what the step gets is the arm's state this much earlier (docs/hardware.md).
  std::unique_ptr<agent::MeasurementDelay> delay;
  std::unique_ptr<agent::Agent> agent;
  std::unique_ptr<StateCsv> log;
  Vector u;
  Vector tau;
  Vector qdd_logged;  // the row's q̈: under the command just computed, like the row's tau
};

}  // namespace

SimResult run_simulation(const SwarmSpec& swarm, const SimOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  const int p = static_cast<int>(swarm.robots.size());
  const int dim = swarm.dim();  // coupled coordinates: joints, or 2 in task space
  const control::CouplingGraph graph = make_coupling_graph(swarm);
  if (!options.coupling_checked) graph.validate();
  // One CSV open per robot for the whole run: a swarm of 1,000 exceeds the usual soft limit of
  // 1,024 descriptors; the hard limit is the user's to set.
  if (rlimit fds{}; !options.out_dir.empty() && getrlimit(RLIMIT_NOFILE, &fds) == 0 &&
                    fds.rlim_cur != RLIM_INFINITY && fds.rlim_cur < static_cast<rlim_t>(p) + 64) {
    fds.rlim_cur = fds.rlim_max;
    if (setrlimit(RLIMIT_NOFILE, &fds) != 0 || (fds.rlim_max != RLIM_INFINITY && fds.rlim_max < static_cast<rlim_t>(p) + 64)) {
      spdlog::warn("sim: {} robots need about {} open files and the limit is {} (ulimit -n)", p, p + 64, fds.rlim_cur);
    }
  }

  transport::SimNetwork net(swarm.seed, swarm.network.lease_s, swarm.network.default_link);
  for (const auto& l : swarm.network.links) net.set_link(l.from, l.to, l.impairment);
  transport::ManualClock clock;

  const auto trajectory = make_trajectory(swarm.trajectory, dim);
  if (!options.out_dir.empty()) std::filesystem::create_directories(options.out_dir);

  std::vector<RobotRuntime> rt(static_cast<std::size_t>(p));
  for (int i = 0; i < p; ++i) {
    const RobotSpec& spec = swarm.robots[static_cast<std::size_t>(i)];
    std::vector<std::string> peer_ids;
    std::vector<Vector> gains;
    for (const int j : graph.peers_of(i)) {
      peer_ids.push_back(swarm.robots[static_cast<std::size_t>(j)].id);
      gains.push_back(*graph.gain(i, j));
    }
    auto& r = rt[static_cast<std::size_t>(i)];
    r.endpoint = net.connect(spec.id, peer_ids);
    r.plant = std::make_unique<plants::PlantSimulator>(make_plant(spec.plant), plants::JointState{spec.q0, spec.qd0},
                                                       swarm.integration_substeps);
    if (spec.plant.external()) {
      r.delay = std::make_unique<agent::MeasurementDelay>(spec.dof(), swarm.sim_measurement_delay_s(i), swarm.control_period_s);
    }
    agent::AgentOptions agent_options = swarm.agent;
    agent_options.limits = spec.limits;
    // Each robot reads its own clock (clocks:, exact when none is given); the network and the
    // coordinator run on true time.
    r.clock = std::make_unique<SkewedClock>(clock, spec.clock);
    const transport::Clock* agent_clock = r.clock.get();
    transport::Transport* agent_net = r.endpoint.get();
    if (spec.record && !options.out_dir.empty()) {
      r.record = std::make_unique<AgentRecordFile>(options.out_dir / (spec.id + ".rec"), *r.clock, *r.endpoint,
                                                   record_header(swarm, i, "sim", peer_ids), LogWriter::Mode::Inline);
      record::RecordStart st;
      st.duration_s = swarm.duration_s;
      st.last_step = std::lround(swarm.duration_s / swarm.control_period_s);
      st.incarnation = agent_options.incarnation;
      st.initial_sequence = agent_options.initial_sequence;
      r.record->start(st);
      agent_clock = &r.record->clock();
      agent_net = &r.record->transport();
    }
    r.agent = std::make_unique<agent::Agent>(*agent_clock, *agent_net, make_tracker(spec, swarm.coupling.space), gains,
                                             agent_options, trajectory->clone(), 0);
    const int n = spec.dof();  // a task-space swarm may mix joint counts
    r.u = Vector::Zero(n);
    r.tau = Vector::Zero(n);
    r.qdd_logged = Vector::Zero(n);
    if (!options.out_dir.empty()) {
      r.log = std::make_unique<StateCsv>(options.out_dir / (spec.id + ".csv"), n, swarm.task_space() ? dim : 0);
    }
  }

  control::SwarmMetrics metrics(graph);
  std::vector<ErrorSeries> series(static_cast<std::size_t>(p));
  for (int i = 0; i < p; ++i) series[static_cast<std::size_t>(i)].id = swarm.robots[static_cast<std::size_t>(i)].id;
  // The errors are measured in the coupling space: q, or the end-effector x in task space.
  std::vector<Vector> y(static_cast<std::size_t>(p), Vector::Zero(dim));
  std::vector<Vector> desired(static_cast<std::size_t>(p), Vector::Zero(dim));
  control::TrajectorySample truth = trajectory->make_sample();
  transport::DesiredMessage dmsg;

  const TimeNs period = transport::from_seconds(swarm.control_period_s);
  const long last_step = std::lround(swarm.duration_s / swarm.control_period_s);
  const long progress_every = std::max(1L, last_step / 10);
  const long desired_every = swarm.desired_every();
  SimResult result;
  result.swarm = swarm.name;

  for (long k = 0; k <= last_step; ++k) {
    const TimeNs now = k * period;
    const double t = transport::to_seconds(now);
    clock.set(now);
    for (const auto& d : swarm.network.dropouts) {
      net.set_offline(d.robot, t >= d.from_s && t < d.to_s);
    }

    trajectory->evaluate(t, truth);
    if (k % desired_every == 0) {  // runtime.desired_period, as the coordinator streams it
      dmsg.sequence = static_cast<std::uint64_t>(k + 1);
      dmsg.source_time = now;
      dmsg.q = truth.pos;
      dmsg.qd = truth.vel;
      dmsg.qdd = truth.acc;
      net.coordinator().publish_desired(dmsg);
    }
    net.deliver_until(now);

    for (int i = 0; i < p; ++i) {
      auto& r = rt[static_cast<std::size_t>(i)];
      const auto& s = r.plant->state();
      agent::Measurement m{&s.q, &s.qd, &r.plant->acceleration()};
      if (r.delay) {
        r.delay->push(s.q, s.qd, r.plant->acceleration());
        m = r.delay->measurement();
      }
      if (r.record) r.record->begin_step(k, now, m);
      r.agent->step(m, r.u);
      if (r.record) r.record->end_step();
      for (std::size_t j = 0; j < r.agent->peer_count(); ++j) {
        if (r.agent->peer_position(j) != nullptr) r.ages.add(r.agent->peer_age(j));
      }
      r.tau = r.plant->model().input_gain().cwiseProduct(r.u);
      // The errors are the arms' true ones: a delayed measurement (r.delay) is what the step saw.
      if (r.delay) {
        if (swarm.task_space()) {
          y[static_cast<std::size_t>(i)] = r.plant->model().end_effector(s.q);
        } else {
          y[static_cast<std::size_t>(i)] = s.q;
        }
      } else {
        y[static_cast<std::size_t>(i)] = r.agent->last_step().position;
      }
      desired[static_cast<std::size_t>(i)] = truth.pos;
    }
    metrics.add(y, desired);

    if (k % swarm.log_every == 0 || k == last_step) {
      for (int i = 0; i < p; ++i) {
        auto& r = rt[static_cast<std::size_t>(i)];
        if (r.log) {
          const auto& st = r.plant->state();
          const auto& rec = r.agent->last_step();
          r.plant->acceleration_under(r.u, r.qdd_logged);
          r.log->row(t, st.q, st.qd, r.qdd_logged, rec.desired_q, rec.reference_q, r.tau, rec.position,
                     metrics.last_sync(i), metrics.last_tracking(i), k);
        }
        auto& es = series[static_cast<std::size_t>(i)];
        es.t.push_back(t);
        es.sync.push_back(metrics.last_sync(i));
        es.tracking.push_back(metrics.last_tracking(i));
      }
    }
    if (options.progress && k > 0 && (k % progress_every == 0 || k == last_step)) {
      options.progress(t, swarm.duration_s, metrics.swarm_sync().final);
    }
    if (k == last_step) break;
    for (auto& r : rt) r.plant->advance(r.u, swarm.control_period_s);
    for (int i = 0; i < p && !result.diverged; ++i) {
      const auto& s = rt[static_cast<std::size_t>(i)].plant->state();
      if (!s.q.allFinite() || !s.qd.allFinite()) {
        result.diverged = true;
        result.diverged_at_s = transport::to_seconds((k + 1) * period);
        result.diverged_robot = swarm.robots[static_cast<std::size_t>(i)].id;
      }
    }
    if (result.diverged) {
      result.steps = k + 1;
      break;
    }
  }

  if (!result.diverged) result.steps = last_step + 1;
  result.simulated_s = transport::to_seconds((result.steps - 1) * period);
  for (int i = 0; i < p; ++i) {
    RobotResult rr;
    const auto& spec = swarm.robots[static_cast<std::size_t>(i)];
    rr.id = spec.id;
    rr.sync = metrics.sync(i);
    rr.tracking = metrics.tracking(i);
    rr.counters = rt[static_cast<std::size_t>(i)].agent->counters();
    rr.safe_stop = rt[static_cast<std::size_t>(i)].agent->safe_stop();
    if (const auto& d = rt[static_cast<std::size_t>(i)].delay) rr.measurement_delay_s = d->delay_s();
    if (const AgeStats& a = rt[static_cast<std::size_t>(i)].ages; a.count > 0) {
      rr.peer_age_min_s = a.min_s();
      rr.peer_age_max_s = a.max_s();
      rr.peer_age_mean_s = a.mean_s();
      rr.peer_age_count = a.count;
    }
    if (rr.safe_stop.tripped()) spdlog::error("sim: {}: {}", rr.id, describe(rr.safe_stop, 0));
    if (auto& log = rt[static_cast<std::size_t>(i)].log) {
      log->close();  // a failed write was reported when it happened; the count goes to the summary
      rr.log = log->health_json();
    }
    if (auto& rec = rt[static_cast<std::size_t>(i)].record) {
      rec->close(rr.counters.steps);
      rr.record = rec->health_json();
    }
    for (const int j : graph.peers_of(i)) {
      const auto st = net.stats(swarm.robots[static_cast<std::size_t>(j)].id, spec.id);
      rr.samples_sent += st.sent;
      rr.samples_delivered += st.delivered;
      rr.samples_lost += st.lost + st.dropped_offline;
    }
    if (result.diverged) {
      rr.sync.final = rr.tracking.final = std::numeric_limits<double>::quiet_NaN();
    }
    result.max_final_sync_error = control::max_or_nan(result.max_final_sync_error, rr.sync.final);
    result.max_final_tracking_error = control::max_or_nan(result.max_final_tracking_error, rr.tracking.final);
    result.robots.push_back(rr);
  }
  rt.clear();  // flushes the CSV files
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.coupling_edges = graph.edges().size();
  if (rusage u{}; getrusage(RUSAGE_SELF, &u) == 0) result.peak_rss_mib = static_cast<double>(u.ru_maxrss) / 1024.0;  // KiB on Linux
  if (!options.out_dir.empty()) {
    write_summary(swarm, result, options.out_dir / "summary.json");
    if (options.plots) {
      if (gnuplot_available()) {
        write_error_plot(series, options.out_dir / "errors.png", swarm.units());
      } else {
        spdlog::warn("sim: gnuplot (Debian's gnuplot-nox) is missing: no errors.png");
      }
    }
  }
  return result;
}

void write_summary(const SwarmSpec& swarm, const SimResult& result, const std::filesystem::path& file) {
  using nlohmann::json;
  json robots = json::object();
  json safe_stops = json::array();
  // JSON has no NaN: a diverged run reports null errors and says where it diverged.
  auto num = [&](double v) { return std::isfinite(v) && !result.diverged ? json(v) : json(nullptr); };
  for (const auto& r : result.robots) {
    const auto& c = r.counters;
    robots[r.id] = {
        {"final_sync_error", num(r.sync.final)},
        {"max_sync_error", num(r.sync.max)},
        {"rms_sync_error", num(r.sync.rms())},
        {"final_tracking_error", num(r.tracking.final)},
        {"max_tracking_error", num(r.tracking.max)},
        {"rms_tracking_error", num(r.tracking.rms())},
        {"samples_received", c.samples_accepted},
        {"samples_lost", r.samples_lost},
        {"samples_sent_by_peers", r.samples_sent},
        // Measured by the receiving robot's own clock: clock errors (clocks:) show here.
        {"peer_age_us", peer_age_summary_json(r.peer_age_min_s, r.peer_age_mean_s, r.peer_age_max_s, r.peer_age_count)},
    };
    robots[r.id].update(agent_counters_json(c));
    if (!r.log.is_null()) robots[r.id]["log"] = r.log;
    if (!r.record.is_null()) robots[r.id]["record"] = r.record;
    if (r.measurement_delay_s >= 0.0) {
      robots[r.id]["hardware"] = {{"type", "ros2_control"}, {"modeled_measurement_delay_s", r.measurement_delay_s}};
    }
    robots[r.id]["safe_stop"] = safe_stop_json(r.safe_stop, 0);
    if (r.safe_stop.tripped()) {
      json e = robots[r.id]["safe_stop"];
      e.erase("tripped");
      e["robot"] = r.id;
      safe_stops.push_back(e);
    }
  }
  const json summary = {
      {"swarm", swarm.name},
      {"source", swarm.source.string()},
      {"mode", "sim"},
      {"units", swarm.units()},  // the errors are on q [rad] or, in task space, on x [m]
      {"coupling_space", control::to_string(swarm.coupling.space)},
      {"control_period", swarm.control_period_s},
      {"duration", swarm.duration_s},
      {"seed", swarm.seed},
      {"steps", result.steps},
      {"max_final_sync_error", num(result.max_final_sync_error)},
      {"max_final_tracking_error", num(result.max_final_tracking_error)},
      {"diverged", result.diverged},
      // As in `launch`: finite errors and no agent stopped itself (docs/hardening.md).
      {"converged", !result.diverged && safe_stops.empty() && std::isfinite(result.max_final_sync_error) &&
                        std::isfinite(result.max_final_tracking_error)},
      {"safe_stops", safe_stops},
      {"robots", robots},
      {"coupling_edges", result.coupling_edges},
  };
  json full = summary;
  if (result.diverged) {
    full["diverged_at"] = result.diverged_at_s;
    full["diverged_robot"] = result.diverged_robot;
  }
  std::ofstream out(file);
  out << full.dump(2) << '\n';
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

}  // namespace robosync::swarm
