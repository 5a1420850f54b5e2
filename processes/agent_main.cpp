// robosync-agent: one robot of a swarm as its own process. It reaches its arm through one seam
// (agent/hardware.hpp: simulated here, or a driver over ros2_control's topics), publishes its
// state on DDS, waits for the coordinator's start command, then runs the same Agent step as
// `robosync sim` at the swarm's control period on absolute deadlines of the steady clock.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>

#include "robosync/agent/agent.hpp"
#include "robosync/agent/hardware.hpp"
#include "robosync/agent/realtime.hpp"
#include "robosync/agent/swarm_clock.hpp"
#include "robosync/swarm/agent_record.hpp"
#include "robosync/swarm/run_outputs.hpp"
#include "robosync/swarm/dds_config.hpp"
#include "robosync/swarm/health_file.hpp"
#include "robosync/swarm/measure.hpp"
#include "robosync/swarm/thread_switches.hpp"
#include "robosync/swarm/process_main.hpp"
#include "robosync/ros2/ros2_control_hardware.hpp"
#include "robosync/ros2/ros2_mirror.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/plants/simulator.hpp"
#include "robosync/transport/dds.hpp"
#include "robosync/transport/dds_factory.hpp"

namespace {

/// Space taken for <id>.json at the start [bytes]: a run's JSON is a few KiB.
constexpr std::size_t kJsonReserve = 64 * 1024;

using robosync::transport::TimeNs;
namespace rs = robosync;


struct Args {
  std::string swarm;
  std::string robot;
  std::string out = ".";
  std::optional<int> domain;
  std::optional<double> lease;
  std::optional<std::string> middleware;
  double wait_timeout_s = 120.0;
  double inject_clock_offset_s = 0.0;
};

std::uint64_t random_incarnation() {
  std::random_device rd;
  return (static_cast<std::uint64_t>(rd()) << 32U) ^ rd() ^ static_cast<std::uint64_t>(::getpid());
}

using rs::swarm::distribution_us;

/// How long a secured agent waits for its peers and the coordinator before it starts its
/// handshakes over: twice the slowest secured matching seen here (4.6 s, docs/security.md), well
/// inside the coordinator's default ready timeout (30 s).
constexpr double kSecuredRematch_s = 10.0;

int run(const Args& a) {
  const TimeNs process_start = rs::agent::steady_now();  // `robosync scale`: discovery time
  rs::swarm::SwarmSpec spec = rs::swarm::load_swarm_file(a.swarm);
  if (a.domain) spec.dds.domain = *a.domain;
  if (a.lease) {
    // The file's lease was checked against runtime.state_period by the loader; this one was not.
    spec.dds.lease_s = *a.lease;
    if (const auto why = spec.lease_too_short_for_state(spec.dds.lease_s); !why.empty()) {
      spdlog::error("agent {}: --lease: {} (in {})", a.robot, why, a.swarm);
      return 2;
    }
  }
  const int me = spec.index_of(a.robot);
  if (me < 0) {
    std::string ids;
    for (const auto& r : spec.robots) ids += (ids.empty() ? "" : ", ") + r.id;
    spdlog::error("agent: no robot '{}' in {} (robots: {})", a.robot, a.swarm, ids);
    return 2;
  }
  const auto& robot = spec.robots[static_cast<std::size_t>(me)];
  const int n = robot.dof();   // this arm's joints (a task-space swarm may mix arms)
  const int dim = spec.dim();  // the coupled coordinates
  const auto graph = rs::swarm::make_coupling_graph(spec);
  std::vector<std::string> peer_ids;
  std::vector<rs::agent::Vector> gains;
  for (const int j : graph.peers_of(me)) {
    peer_ids.push_back(spec.robots[static_cast<std::size_t>(j)].id);
    gains.push_back(*graph.gain(me, j));
  }
  const std::string tag = "agent " + robot.id;

  const auto middleware = rs::swarm::middleware_for(spec, me, a.middleware);
  // Swarm time (docs/hosts.md): every stamp this process sends, the control step's clock and the
  // impairment layer's. The loop itself sleeps on CLOCK_MONOTONIC.
  rs::agent::SwarmClock clock(rs::swarm::injected_clock_offset(a.inject_clock_offset_s, tag));
  rs::transport::ImpairedEndpoint* impaired = nullptr;
  const std::uint64_t incarnation = random_incarnation();
  // A participant, wrapped in the impairment layer when the swarm file asks (network.apply_to_dds).
  // Called again when a secured agent starts its handshakes over with a new participant. It
  // answers the coordinator's clock probes from the start, on the swarm clock.
  auto make_endpoint = [&]() -> std::unique_ptr<rs::transport::AgentEndpoint> {
    auto dds = rs::transport::make_dds_agent(middleware, rs::swarm::dds_config(spec, robot.id), robot.id, peer_ids);
    dds->answer_clock_probes(clock, incarnation);
    if (!spec.network.apply_to_dds) return dds;
    auto wrapped = std::make_unique<rs::transport::ImpairedEndpoint>(std::move(dds), clock,
                                                                     rs::swarm::inbound_impairment(spec, me, peer_ids));
    impaired = wrapped.get();
    return wrapped;
  };
  std::unique_ptr<rs::transport::AgentEndpoint> endpoint = make_endpoint();
  if (spec.network.apply_to_dds) {
    const auto d = spec.network.default_link;
    spdlog::info("{}: network.apply_to_dds: inbound samples impaired (default link: delay {} s, jitter {} s, loss {}{})",
                 tag, d.delay_s, d.jitter_s, d.loss, spec.network.links.empty() ? "" : ", with per-link overrides");
  }
  spdlog::info("{}: pid {} on {} DDS domain {} partition '{}', {} peers, incarnation {:016x}", tag, ::getpid(),
               rs::transport::to_string(middleware), spec.dds.domain, spec.name, peer_ids.size(), incarnation);

  // Mirrored to ROS 2 (ros2.mirror): also at rest before the run, so ROS 2 tools see the arm at once.
  const auto mirror = rs::ros2::Ros2Mirror::create(spec, me, middleware, rs::swarm::dds_config(spec, robot.id),
                                                  static_cast<std::size_t>(std::lround(spec.duration_s / spec.control_period_s)) + 1,
                                                  clock);
  if (mirror) {
    spdlog::info("{}: mirrored to ROS 2 on {} every {} control period(s){}", tag, mirror->topic(), mirror->every(),
                 mirror->tf() ? ", with its robot_description, /tf_static and /tf" : "");
  }
  const rs::agent::Vector no_torque = rs::agent::Vector::Zero(n);

  // The arm, through the hardware seam (plant.hardware); the controller's model of it, for the
  // kinematics and the input gain, whatever the hardware.
  const auto model = rs::swarm::make_plant(robot.plant);
  const auto expected_steps = static_cast<std::size_t>(std::lround(spec.duration_s / spec.control_period_s)) + 1;
  const auto hardware = rs::ros2::make_hardware(spec, me, middleware, rs::swarm::dds_config(spec, robot.id), expected_steps);
  auto* simulated = dynamic_cast<rs::agent::SimulatedHardware*>(hardware.get());
  auto* external = dynamic_cast<rs::ros2::Ros2ControlHardware*>(hardware.get());
  if (external != nullptr) {
    const auto rc = spec.ros2_control(me);
    spdlog::info("{}: hardware ros2_control: JointState from {}, effort commands to {} (joints {})", tag, rc.joint_states,
                 rc.commands, fmt::join(rc.joints, ", "));
  }
  rs::agent::Measurement measured;

  // Wait for the start command, announcing ourselves so peers hear us before the run.
  rs::transport::StateMessage hold;
  hold.robot_id = robot.id;
  hold.incarnation = incarnation;
  rs::transport::AgentStatus status;
  status.robot_id = robot.id;
  status.incarnation = incarnation;
  rs::transport::RunCommand cmd;
  const TimeNs waited_from = rs::agent::steady_now();
  TimeNs endpoint_since = waited_from;
  TimeNs all_heard_at = 0;  // first instant every peer's samples had arrived
  bool driver_warned = false;
  rs::swarm::HealthFile health;
  while (true) {
    if (rs::swarm::g_stop_requested) return 0;
    const TimeNs now = rs::agent::steady_now();
    health.beat(now);
    clock.resync();
    const TimeNs stamp = clock.now();
    hardware->read(now, measured);
    // An external arm not measured yet has no state to announce (a zero one would mislead).
    const bool has_state = external == nullptr || external->measured();
    if (has_state) {
      hold.sequence += 1;
      hold.source_time = stamp;
      hold.q = *measured.q;
      hold.qd = *measured.qd;
      hold.qdd = rs::agent::Vector::Zero(n);
      if (spec.task_space()) {
        // Task-space peers validate x: announce it too, so the pre-run samples are not counted
        // as malformed once their agents start.
        rs::plants::TaskJacobian J(2, n);
        model->jacobian(hold.q, J);
        hold.x = model->end_effector(hold.q);
        hold.xd = J * hold.qd;
        hold.xdd = rs::agent::Vector::Zero(dim);
      }
      endpoint->publish_state(hold);
      if (mirror) mirror->publish(stamp, hold.q, hold.qd, no_torque);
    }
    if (external != nullptr && !has_state && rs::transport::to_seconds(now - waited_from) > 5.0 && !driver_warned) {
      driver_warned = true;
      spdlog::warn("{}: waiting for its driver: {}", tag, hardware->problem());
    }
    // A peer that has never been heard from is not matched yet: "ready" means every peer's
    // samples reach us, so the coupling can start complete.
    std::uint32_t heard = 0;
    for (std::size_t k = 0; k < peer_ids.size(); ++k) heard += endpoint->peer_stats(k).received > 0 ? 1 : 0;
    if (heard == peer_ids.size() && all_heard_at == 0) all_heard_at = now;
    if (spec.dds.secured() && (heard < peer_ids.size() || !endpoint->coordinator_alive()) &&
        rs::transport::to_seconds(now - endpoint_since) > kSecuredRematch_s) {
      // Secured matching is a handshake per pair of participants, and Fast DDS 2.9.1 gives up on
      // a pair whose handshake failed (seen under load: one agent never matched in 30 s,
      // docs/security.md): a new participant starts every handshake afresh.
      spdlog::warn("{}: DDS Security: {} of {} peers and {} matched after {:.0f} s: new participant", tag, heard,
                   peer_ids.size(), endpoint->coordinator_alive() ? "the coordinator" : "not the coordinator", kSecuredRematch_s);
      endpoint.reset();
      impaired = nullptr;
      endpoint = make_endpoint();
      endpoint_since = now;
    }
    status.time = stamp;
    // Ready: every peer heard, and the arm measured (an external one's driver is up).
    status.phase = heard == peer_ids.size() && has_state ? rs::transport::AgentPhase::Ready : rs::transport::AgentPhase::Waiting;
    status.coordinator_alive = endpoint->coordinator_alive();
    endpoint->publish_status(status);
    if (endpoint->latest_command(cmd) && cmd.kind == rs::transport::CommandKind::Start) break;
    if (rs::transport::to_seconds(now - waited_from) > a.wait_timeout_s) {
      spdlog::error("{}: no start command from the coordinator within {} s (domain {}, swarm '{}')", tag,
                    a.wait_timeout_s, spec.dds.domain, spec.name);
      return 4;
    }
    rs::agent::sleep_until(now + 20'000'000, &rs::swarm::g_stop_requested);
  }

  rs::swarm::TrajectorySpec traj_spec = spec.trajectory;
  if (!cmd.trajectory_yaml.empty()) {
    traj_spec = rs::swarm::parse_trajectory_yaml(cmd.trajectory_yaml, spec.coupling.space, dim,
                                               "the coordinator's start command");
  }
  const double duration_s = cmd.duration_s > 0.0 ? cmd.duration_s : spec.duration_s;
  rs::agent::AgentOptions options = spec.agent;
  options.incarnation = incarnation;
  options.initial_sequence = hold.sequence;
  if (impaired != nullptr) {
    // Dropouts count from the run's start; the held copies take their sizes now, not in the loop.
    impaired->impairment().set_origin(cmd.start_time);
    rs::transport::DesiredMessage desired_like;
    desired_like.q = desired_like.qd = desired_like.qdd = rs::agent::Vector::Zero(dim);
    impaired->impairment().warm_up(hold, desired_like);
  }
  options.limits = robot.limits;
  std::filesystem::create_directories(a.out);
  // `record:` (docs/record.md): the step's clock and transport go through the recorder, its
  // frames to <id>.rec from a writer thread of their own, like the CSV's.
  const auto record_file = std::filesystem::path(a.out) / (robot.id + ".rec");
  std::unique_ptr<rs::swarm::AgentRecordFile> recording;
  if (robot.record) {
    recording = std::make_unique<rs::swarm::AgentRecordFile>(record_file, clock, *endpoint,
                                                             rs::swarm::record_header(spec, me, "agent", peer_ids),
                                                             rs::swarm::LogWriter::Mode::Background);
  }
  rs::agent::Agent agent(recording ? recording->clock() : clock, recording ? recording->transport() : *endpoint,
                         rs::swarm::make_tracker(robot, spec.coupling.space), gains, options,
                         rs::swarm::make_trajectory(traj_spec, dim), cmd.start_time);

  const auto warnings = rs::agent::apply_realtime({spec.realtime.fifo_priority, spec.realtime.lock_memory, spec.realtime.cpu});
  for (const auto& w : warnings) spdlog::warn("{}: {}", tag, w);

  const TimeNs period = rs::transport::from_seconds(spec.control_period_s);
  const long last = std::lround(duration_s / spec.control_period_s);
  // The start is a swarm instant; this host's loop sleeps to it on its own monotonic clock.
  const TimeNs start_mono = clock.to_monotonic(cmd.start_time);
  const TimeNs now0 = rs::agent::steady_now();
  const long first = now0 > start_mono ? static_cast<long>((now0 - start_mono + period - 1) / period) : 0;
  if (first > last) {
    spdlog::error("{}: run {} already ended (it started {:.3f} s ago in swarm time; if this host's clock is off, "
                  "synchronize it: docs/hosts.md)",
                  tag, cmd.run_id, rs::transport::to_seconds(clock.now() - cmd.start_time));
    return 4;
  }
  if (first > 0) spdlog::info("{}: joining run {} under way at step {} (t = {:.3f} s)", tag, cmd.run_id, first, static_cast<double>(first) * spec.control_period_s);
  if (recording) {
    rs::record::RecordStart st;
    st.run_id = cmd.run_id;
    st.start_time = cmd.start_time;
    st.start_monotonic = start_mono;
    st.duration_s = duration_s;
    st.trajectory_yaml = cmd.trajectory_yaml;
    st.first_step = first;
    st.last_step = last;
    st.incarnation = options.incarnation;
    st.initial_sequence = options.initial_sequence;
    recording->start(st);
    spdlog::info("{}: recording its step to {}", tag, record_file.string());
  }

  // The CSV from a writer thread: a full or failing disk loses rows (counted), never the loop.
  rs::swarm::StateCsv csv(std::filesystem::path(a.out) / (robot.id + ".csv"), n, spec.task_space() ? dim : 0,
                          rs::swarm::LogWriter::Mode::Background);
  // The run's JSON is written at the end: its space is taken now, so a disk the CSV fills up
  // meanwhile still takes it (docs/hardening.md, "A full disk").
  const auto json_file = std::filesystem::path(a.out) / (robot.id + ".json");
  if (!rs::swarm::reserve_file(json_file, kJsonReserve)) {
    spdlog::warn("{}: cannot reserve {} KiB for {}: on a disk that fills up during the run it may not be written", tag,
                 kJsonReserve / 1024, json_file.string());
  }
  const auto steps = static_cast<std::size_t>(last - first + 1);
  std::vector<double> lateness_ns;
  lateness_ns.reserve(steps);
  std::vector<std::vector<double>> age_by_peer_ns(peer_ids.size());  // same- vs cross-vendor pairs
  for (auto& v : age_by_peer_ns) v.reserve(steps);
  std::uint64_t overruns = 0, late_wakeups = 0, coordinator_lost = 0;
  // When each peer left or (re)entered the coupling: the fault tests read these.
  nlohmann::json peer_events = nlohmann::json::array();
  std::vector<bool> in_use(peer_ids.size(), false);
  bool coordinator_alive = true;
  bool stop_reported = false;
  std::vector<bool> duplicate_reported(peer_ids.size(), false);
  rs::agent::Vector u = rs::agent::Vector::Zero(n);
  rs::agent::Vector tau = rs::agent::Vector::Zero(n);
  rs::agent::Vector qdd_logged = rs::agent::Vector::Zero(n);  // a row's q̈: under the row's command
  const long status_every = std::max(1L, std::lround(spec.runtime.status_period_s / spec.control_period_s));
  status.run_id = cmd.run_id;
  status.run_start_time = cmd.start_time;
  status.run_duration_s = duration_s;
  status.phase = rs::transport::AgentPhase::Running;
  rs::transport::RunCommand latest;
  std::uint64_t fallbacks_seen = 0;
  long k = first;
  const double cpu_run_begin = rs::swarm::process_cpu_s();
  // Wake-ups per control step, thread by thread (the control loop runs on this one).
  const auto switches_begin = rs::swarm::thread_switches();
  const int control_tid = rs::swarm::current_tid();
  const TimeNs run_begin = rs::agent::steady_now();
  hardware->activate(run_begin);
  std::uint64_t refused_seen = 0;
  for (; k <= last && !rs::swarm::g_stop_requested; ++k) {
    const TimeNs deadline = start_mono + k * period;
    rs::agent::sleep_until(deadline, &rs::swarm::g_stop_requested);
    const TimeNs wake = rs::agent::steady_now();
    lateness_ns.push_back(static_cast<double>(wake - deadline));
    if (wake - deadline > period / 5) ++late_wakeups;

    // A simulated arm moves here under the command it held since the last step, for as long as
    // actually passed (agent/hardware.hpp); an external one hands its driver's newest state.
    hardware->read(wake, measured);
    if (recording) recording->begin_step(k, wake - start_mono, measured);
    agent.step(measured, u);
    if (recording) recording->end_step();
    hardware->write(wake, u);
    tau = model->input_gain().cwiseProduct(u);
    const rs::agent::Vector& q_now = *measured.q;
    const rs::agent::Vector& qd_now = *measured.qd;
    const auto& rec = agent.last_step();
    if (mirror) mirror->step(k - first, rec.time, q_now, qd_now, tau);
    double sync = 0.0;
    for (std::size_t j = 0; j < agent.peer_count(); ++j) {
      const auto* qj = agent.peer_position(j);
      if (qj != nullptr) {
        sync = std::max(sync, (rec.position - *qj).norm());  // in the coupling space
        age_by_peer_ns[j].push_back(static_cast<double>(agent.peer_age(j)));
      }
      if ((qj != nullptr) != in_use[j]) {
        in_use[j] = qj != nullptr;
        const double t = rs::transport::to_seconds(wake - start_mono);
        peer_events.push_back({{"peer", peer_ids[j]}, {"event", in_use[j] ? "joined" : "left"}, {"t", t}});
        if (k > first) spdlog::info("{}: peer {} {} the coupling at t = {:.3f} s", tag, peer_ids[j], in_use[j] ? "joined" : "left", t);
      }
    }
    const double tracking = (rec.position - rec.desired_q).norm();
    if ((k - first) % spec.log_every == 0 || k == last) {
      if (simulated != nullptr) {
        simulated->plant().acceleration_under(u, qdd_logged);
      } else {
        qdd_logged = *measured.qdd;  // an external arm's: estimated from its velocities
      }
      csv.row(rs::transport::to_seconds(wake - start_mono), q_now, qd_now, qdd_logged, rec.desired_q,
              rec.reference_q, tau, rec.position, sync, tracking, k);
    }
    if (agent.safe_stop().tripped() && !stop_reported) {
      stop_reported = true;
      if (agent.safe_stop().measurement_lost()) {
        spdlog::error("{}: {}: {}; commanding nothing and no longer publishing its state (its peers drop it)", tag,
                      rs::swarm::describe(agent.safe_stop(), cmd.start_time), hardware->problem());
        hardware->deactivate(wake);
      } else {
        spdlog::error("{}: {}: holding the arm at rest (zero velocity) until the run ends", tag,
                      rs::swarm::describe(agent.safe_stop(), cmd.start_time));
      }
      status.phase = rs::transport::AgentPhase::Failed;
    }

    if ((k - first) % status_every == 0) {
      // A killed agent loses at most a status period of rows (the soak test checks the rest), and of its record.
      csv.flush();
      if (recording) recording->flush();
      if (external != nullptr) {
        std::uint64_t refused = 0;
        for (const auto c : external->stats().refused) refused += c;
        if (refused > refused_seen) {
          spdlog::warn("{}: {} JointState(s) from its driver refused since the last report (the last: {}); none reached the controller",
                       tag, refused - refused_seen, rs::ros2::to_string(external->last_refusal()));
          refused_seen = refused;
        }
      }
      for (std::size_t j = 0; j < peer_ids.size(); ++j) {
        const auto st = endpoint->peer_stats(j);
        if (st.duplicate > 0 && !duplicate_reported[j]) {
          duplicate_reported[j] = true;
          spdlog::error("{}: two writers claim robot id '{}': the second one's samples are dropped (duplicate_id)", tag,
                        peer_ids[j]);
        }
      }
      // Lost: its command writer is unmatched (takes a participant lease), or its q_d stream went
      // stale for most of this status period (we fell back to our own copy): whichever is first.
      const std::uint64_t fallbacks = agent.counters().desired_fallbacks;
      const bool stream_stale = fallbacks - fallbacks_seen > static_cast<std::uint64_t>(status_every / 2);
      fallbacks_seen = fallbacks;
      const bool alive = endpoint->coordinator_alive() && !stream_stale;
      if (alive != coordinator_alive) {
        coordinator_alive = alive;
        if (!alive) ++coordinator_lost;
        if (alive) {
          spdlog::info("{}: coordinator back", tag);
        } else {
          spdlog::warn("{}: coordinator lost at t = {:.3f} s: following the trajectory it gave", tag,
                       static_cast<double>(k) * spec.control_period_s);
        }
      }
      health.beat(wake);
      clock.resync();  // slews, never steps: the step's clock stays monotonic
      status.time = clock.from_monotonic(wake);
      status.steps = agent.counters().steps;
      status.overruns = overruns;
      status.peers_used = static_cast<std::uint32_t>(rec.peers_used);
      status.sync_error = sync;
      status.tracking_error = tracking;
      status.coordinator_alive = alive;
      endpoint->publish_status(status);
      if (endpoint->latest_command(latest) && latest.run_id == cmd.run_id && latest.kind == rs::transport::CommandKind::Stop) {
        spdlog::info("{}: stop command at t = {:.3f} s", tag, static_cast<double>(k) * spec.control_period_s);
        ++k;
        break;
      }
    }
    if (rs::agent::steady_now() > deadline + period) ++overruns;
  }
  hardware->deactivate(rs::agent::steady_now());
  const double cpu_run_s = rs::swarm::process_cpu_s() - cpu_run_begin;
  const double run_wall_s = rs::transport::to_seconds(rs::agent::steady_now() - run_begin);
  const auto context_switches = rs::swarm::thread_switches_json(switches_begin, rs::swarm::thread_switches(),
                                                                static_cast<double>(k - first), control_tid);
  csv.flush();
  status.phase = rs::transport::AgentPhase::Done;
  status.steps = agent.counters().steps;
  status.overruns = overruns;
  for (int i = 0; i < 3; ++i) endpoint->publish_status(status);

  const auto& c = agent.counters();
  std::uint64_t received = 0, lost = 0, deadline_missed = 0, duplicate = 0, backwards = 0;
  nlohmann::json duplicate_ids = nlohmann::json::array();
  for (std::size_t j = 0; j < peer_ids.size(); ++j) {
    const auto st = endpoint->peer_stats(j);
    received += st.received;
    lost += st.lost;
    deadline_missed += st.deadline_missed;
    duplicate += st.duplicate;
    backwards += st.backwards;
    if (st.duplicate > 0) duplicate_ids.push_back(peer_ids[j]);
  }
  std::vector<double> age_ns;  // all peers together
  for (const auto& v : age_by_peer_ns) age_ns.insert(age_ns.end(), v.begin(), v.end());
  nlohmann::json age_by_peer = nlohmann::json::object();
  for (std::size_t j = 0; j < peer_ids.size(); ++j) age_by_peer[peer_ids[j]] = distribution_us(age_by_peer_ns[j]);
  nlohmann::json out = {
      {"robot", robot.id},
      {"middleware", rs::transport::to_string(middleware)},
      {"pid", ::getpid()},
      {"incarnation", fmt::format("{:016x}", incarnation)},
      {"run_id", cmd.run_id},
      // This host's CLOCK_MONOTONIC at the start (what local tools compare with), and the start
      // as the swarm has it (swarm time, the stamps' base).
      {"start_time_ns", start_mono},
      {"start_swarm_time_ns", cmd.start_time},
      {"clock", {{"swarm_minus_monotonic_ns", clock.offset()},
                 {"injected_offset_s", a.inject_clock_offset_s}}},
      {"first_step", first},
      {"steps", c.steps},
      {"completed", k > last},
      {"overruns", overruns},
      {"late_wakeups", late_wakeups},
      {"wakeup_lateness_us", distribution_us(lateness_ns)},
      {"peer_age_us", distribution_us(age_ns)},
      {"peer_age_us_by_peer", age_by_peer},
      {"samples_received", received},
      {"samples_lost", lost},
      {"deadline_missed", deadline_missed},
      {"coordinator_lost", coordinator_lost},
      {"realtime_warnings", warnings},
      {"timer_slack_ns", rs::agent::timer_slack_ns()},
      {"peer_events", peer_events},
      // CLOCK_MONOTONIC ns, comparable across the host's processes (`robosync scale`).
      {"process_start_ns", process_start},
      {"all_peers_heard_ns", all_heard_at},
      {"cpu_run_s", cpu_run_s},
      {"run_wall_s", run_wall_s},
      {"context_switches", context_switches},
      {"cpu_total_s", rs::swarm::process_cpu_s()},
  };
  out.update(rs::swarm::agent_counters_json(c));
  out["dropped"]["unknown_robot"] = endpoint->dropped_unknown_robot();
  if (impaired != nullptr) {
    const auto& imp = impaired->impairment();
    auto link_json = [](const rs::transport::LinkStats& l) {
      return nlohmann::json{{"seen", l.sent}, {"lost", l.lost}, {"delivered", l.delivered},
                            {"dropped_offline", l.dropped_offline}, {"overflow", l.overflow}};
    };
    nlohmann::json links = nlohmann::json::object();
    for (std::size_t j = 0; j < peer_ids.size(); ++j) links[peer_ids[j]] = link_json(imp.link_stats(j));
    links[rs::transport::SimNetwork::kCoordinatorId] = link_json(imp.desired_link_stats());
    out["impairment"] = {{"links", links}, {"suppressed_publishes", imp.suppressed_publishes()}};
  }
  out["dropped"]["impersonating"] = endpoint->dropped_impersonating();
  out["secured"] = spec.dds.secured();
  // Refused by the receive side before the agent saw them (peer_slots.hpp); the agent's own
  // "backwards" count adds those that reached it anyway.
  out["dropped"]["duplicate_id"] = duplicate;
  out["dropped"]["backwards"] = out["dropped"]["backwards"].get<std::uint64_t>() + backwards;
  out["dropped"]["backwards_at_receive"] = backwards;  // of those, what the transport refused
  out["duplicate_ids"] = duplicate_ids;
  out["safe_stop"] = rs::swarm::safe_stop_json(agent.safe_stop(), cmd.start_time);
  out["hardware"] = {{"type", robot.plant.hardware}};
  if (external != nullptr) {
    const auto& hs = external->stats();
    auto ages = hs.age_ns;
    auto round_trips = hs.round_trip_ns;
    const auto rc = spec.ros2_control(me);
    nlohmann::json refused = nlohmann::json::object();
    for (int p = 1; p < rs::ros2::kJointStateProblems; ++p) refused[rs::ros2::to_string(static_cast<rs::ros2::JointStateProblem>(p))] = hs.refused[p];
    out["hardware"].update({{"joint_states", rc.joint_states},
                            {"commands", rc.commands},
                            {"joints", rc.joints},
                            {"received", hs.received},
                            {"superseded", hs.superseded},
                            {"refused", refused},
                            {"fresh_steps", hs.fresh_steps},
                            {"held_steps", hs.held_steps},
                            {"stale_steps", hs.stale_steps},
                            {"commands_written", hs.commands},
                            {"measurement_age_us", distribution_us(ages)},
                            {"round_trip_us", distribution_us(round_trips)},
                            {"round_trips", hs.round_trip_ns.size()},
                            {"matched_drivers_at_end", external->matched_drivers()},
                            {"matched_controllers_at_end", external->matched_controllers()}});
    if (agent.safe_stop().measurement_lost()) out["hardware"]["problem"] = hardware->problem();
  }
  if (mirror) {
    const bool flushed = mirror->flush(std::chrono::milliseconds(500));
    if (!flushed) spdlog::warn("{}: ROS 2 mirror: not every reader acknowledged the last samples within 0.5 s", tag);
    out["ros2_mirror"] = {{"topic", mirror->topic()},
                          {"flushed", flushed},
                          {"every", mirror->every()},
                          {"tf", mirror->tf()},
                          {"matched_at_end", mirror->matched()},
                          {"publish_us", distribution_us(mirror->publish_ns())}};
  }
  csv.close();
  out["log"] = csv.health_json();
  if (recording) {
    recording->close(c.steps);
    out["record"] = recording->health_json();
    if (const auto frames_lost = out["record"]["frames_lost"].get<std::uint64_t>(); frames_lost > 0) {
      spdlog::error("{}: the record lost {} steps ({}): it replays up to the first", tag, frames_lost,
                    out["record"]["error"].is_null() ? "the writer fell behind" : out["record"]["error"].get<std::string>());
    }
  }
  if (const auto h = csv.health(); h.rows_lost > 0) {
    spdlog::error("{}: {} CSV rows could not be written ({}); {} were", tag, h.rows_lost, h.first_error, h.rows_written);
  }
  if (const auto failed = rs::swarm::write_reserved(json_file, out.dump(2) + '\n'); !failed.empty()) {
    spdlog::error("{}: cannot write the run's JSON: {}", tag, failed);
  }
  spdlog::info("{}: {} steps, {} overruns, {} late wake-ups, {} samples received, {} lost", tag, c.steps, overruns,
               late_wakeups, received, lost);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"robosync-agent: one robot of a swarm, in its own process on DDS"};
  Args a;
  app.add_option("--swarm", a.swarm, "swarm YAML file")->required()->check(CLI::ExistingFile);
  app.add_option("--robot", a.robot, "this robot's id in the swarm file")->required();
  app.add_option("--out", a.out, "where <id>.csv and <id>.json go")->capture_default_str();
  app.add_option("--domain", a.domain, "override the swarm file's DDS domain")->check(CLI::Range(0, 232));
  app.add_option("--lease", a.lease, "override the swarm file's liveliness lease [s]")->check(CLI::PositiveNumber);
  app.add_option("--middleware", a.middleware, "override the swarm file's DDS implementation")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  app.add_option("--wait-timeout", a.wait_timeout_s, "give up waiting for the start command after [s]")->capture_default_str();
  // Tests of clock errors only: refused unless ROBOSYNC_TESTING=1 (rs::swarm::injected_clock_offset).
  app.add_option("--inject-clock-offset", a.inject_clock_offset_s)->group("");
  CLI11_PARSE(app, argc, argv);

  return rs::swarm::guarded_main("agent " + a.robot, [&] { return run(a); });
}
