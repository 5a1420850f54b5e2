// robosync-coordinator: waits until every agent of the swarm is up and hears its peers, sends the
// start command (common start time and the trajectory's definition), streams q_d every control
// period, watches the agents' status and ends the run at its duration.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>

#include "robosync/agent/realtime.hpp"
#include "robosync/agent/swarm_clock.hpp"
#include "robosync/swarm/clock_check.hpp"
#include "robosync/swarm/dds_config.hpp"
#include "robosync/swarm/health_file.hpp"
#include "robosync/swarm/log_writer.hpp"
#include "robosync/swarm/measure.hpp"
#include "robosync/swarm/process_main.hpp"
#include "robosync/ros2/ros2_trajectory_input.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/transport/dds.hpp"
#include "robosync/transport/dds_factory.hpp"

namespace {

using robosync::transport::TimeNs;
namespace rs = robosync;


// The clock check's pace before the start (docs/hosts.md, "Clock check"): every wait step, so a
// trusted estimate is there a few probes after an agent is; during the run clock.probe_period.
constexpr TimeNs kProbePeriodReady = 20'000'000;
/// How long after all agents are ready the coordinator waits for their clock estimates.
constexpr double kClockCheckTimeout_s = 5.0;
/// The exit status of a coordinator that refused to start because of the clocks.
constexpr int kClockRefused = 5;

struct Args {
  std::string swarm;
  std::optional<int> domain;
  std::optional<double> lease;
  std::optional<std::string> middleware;
  std::optional<double> ready_timeout;
  std::optional<std::string> out;  // writes coordinator.json (the readiness timeline) there
  bool resume = false;  // take over the run in progress
  bool stop = false;    // stop the run in progress
  double inject_clock_offset_s = 0.0;
};

/// The run the agents report being in (a restarted coordinator learns it from them).
std::optional<rs::transport::AgentStatus> run_in_progress(rs::transport::CoordinatorChannel& channel, double timeout_s) {
  const TimeNs end = rs::agent::steady_now() + rs::transport::from_seconds(timeout_s);
  while (!rs::swarm::g_stop_requested && rs::agent::steady_now() < end) {
    // An agent in a safe stop (Failed) is still in the run, holding its arm until the run's end:
    // a swarm whose agents all stopped themselves is still one to take over (or stop). Found by
    // scripts/soak.sh: after a safe stop, every coordinator restart refused, and agents that
    // were restarted meanwhile waited for a start command that never came.
    std::optional<rs::transport::AgentStatus> stopped;
    for (const auto& s : channel.statuses()) {
      if (s.run_id == 0) continue;
      if (s.phase == rs::transport::AgentPhase::Running) return s;
      if (s.phase == rs::transport::AgentPhase::Failed) stopped = s;
    }
    if (stopped) return stopped;
    rs::agent::sleep_until(rs::agent::steady_now() + 50'000'000, &rs::swarm::g_stop_requested);
  }
  return std::nullopt;
}

/// Who is not ready yet, and why, in words.
std::string missing(const rs::swarm::SwarmSpec& spec, const std::vector<rs::transport::AgentStatus>& statuses,
                    const rs::control::CouplingGraph& graph) {
  std::string out;
  for (std::size_t i = 0; i < spec.robots.size(); ++i) {
    const auto& id = spec.robots[i].id;
    const auto it = std::find_if(statuses.begin(), statuses.end(), [&](const auto& s) { return s.robot_id == id; });
    const auto peers = graph.peers_of(static_cast<int>(i)).size();
    std::string why;
    if (it == statuses.end()) {
      why = "not heard from";
    } else if (it->phase == rs::transport::AgentPhase::Waiting) {
      why = fmt::format("hears {} of its {} peers", it->peers_heard, peers);
    }
    if (!why.empty()) out += (out.empty() ? "" : ", ") + id + " (" + why + ")";
  }
  return out;
}

/// The coordinator's side of the clock check: probes out, exchanges into the ClockCheck.
class ClockProbes {
 public:
  ClockProbes(rs::transport::CoordinatorChannel& channel, const rs::agent::SwarmClock& clock, const rs::swarm::SwarmSpec& spec)
      : channel_(channel), clock_(clock), check_(spec) {
    // A random start: answers to another coordinator's probes (same numbers) do not match ours.
    std::random_device rd;
    seq_ = (static_cast<std::uint64_t>(rd()) << 32U) | rd();
  }
  /// Files what arrived, then sends the next probe.
  void step() {
    collect();
    const TimeNs t1 = channel_.send_clock_probe(++seq_);
    check_.probe_sent(seq_, t1);
  }
  void collect() {
    exchanges_.clear();
    channel_.take_clock_exchanges(exchanges_);
    check_.add(exchanges_, clock_.now());
  }
  rs::swarm::ClockCheck& check() { return check_; }

 private:
  rs::transport::CoordinatorChannel& channel_;
  const rs::agent::SwarmClock& clock_;
  rs::swarm::ClockCheck check_;
  std::uint64_t seq_ = 0;
  std::vector<rs::transport::ClockExchange> exchanges_;
};

/// coordinator.json (DIR/coordinator.json): the readiness timeline and the clock check. Read and
/// updated, not replaced: a coordinator resumed with --resume keeps the first one's timeline.
void write_coordinator_json(const std::optional<std::string>& out, const nlohmann::json& timeline,
                            const rs::swarm::SwarmSpec& spec, const rs::swarm::ClockCheck& check,
                            const rs::transport::CoordinatorChannel& channel, bool final) {
  // `final`: no later write follows (the run's end, or a refusal to start).
  if (!out) return;
  const auto path = std::filesystem::path(*out) / "coordinator.json";
  nlohmann::json j = nlohmann::json::object();
  if (std::ifstream in(path); in) j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) j = nlohmann::json::object();
  j.update(timeline, true);
  j["clock"] = check.swarm_json();
  for (const auto& r : spec.robots) j["agents"][r.id]["clock"] = check.robot_json(r.id);
  // Statuses and clock answers a robot sent in another's name (docs/security.md).
  j["dropped"]["impersonating"] = channel.dropped_impersonating();
  if (const auto failed = rs::swarm::write_reserved(path, j.dump(2) + '\n'); !failed.empty()) {
    spdlog::error("coordinator: cannot write coordinator.json: {}", failed);
  }
  // The last write goes into space taken after the first (docs/hardening.md, "A full disk"): the
  // end of a run on a disk the agents' logs filled.
  if (!final && !rs::swarm::reserve_file(path, 64 * 1024 + 16 * 1024 * spec.robots.size())) {
    spdlog::warn("coordinator: cannot reserve space for {}: on a disk that fills up during the run it may not be written",
                 path.string());
  }
}

int run(const Args& a) {
  rs::swarm::SwarmSpec spec = rs::swarm::load_swarm_file(a.swarm);
  if (a.domain) spec.dds.domain = *a.domain;
  if (a.lease) spec.dds.lease_s = *a.lease;
  if (a.ready_timeout) spec.runtime.ready_timeout_s = *a.ready_timeout;
  const auto graph = rs::swarm::make_coupling_graph(spec);
  const int n = spec.dim();  // q_d, or x_d in a task-space swarm
  const auto middleware = rs::swarm::middleware_for(spec, -1, a.middleware);
  // Swarm time (docs/hosts.md): the start instant, the desired stream's stamps, the agents'
  // statuses and the clock check are in it; the loop sleeps on CLOCK_MONOTONIC. Before the
  // channel: the channel's threads stamp the clock exchange with it until the channel is gone.
  rs::agent::SwarmClock clock(rs::swarm::injected_clock_offset(a.inject_clock_offset_s, "coordinator"));
  auto channel = rs::transport::make_dds_coordinator(middleware, rs::swarm::dds_config(spec, rs::swarm::kCoordinatorParticipant));
  channel->use_clock(clock);
  ClockProbes probes(*channel, clock, spec);
  // ros2.desired_trajectory: a JointTrajectory from ROS 2 replaces the swarm file's trajectory.
  const auto ros2_input = rs::ros2::Ros2TrajectoryInput::create(spec, middleware, rs::swarm::dds_config(spec, rs::swarm::kCoordinatorParticipant),
                                                                clock);
  if (ros2_input) spdlog::info("coordinator: takes trajectory_msgs/msg/JointTrajectory on {}", ros2_input->topic());
  spdlog::info("coordinator: pid {}, swarm '{}' ({} robots) on {} DDS domain {}", ::getpid(), spec.name,
               spec.robots.size(), rs::transport::to_string(middleware), spec.dds.domain);

  rs::swarm::HealthFile health;
  nlohmann::json timeline = nlohmann::json::object();  // coordinator.json's readiness part
  rs::transport::RunCommand cmd;
  cmd.kind = rs::transport::CommandKind::Start;
  cmd.duration_s = spec.duration_s;
  cmd.trajectory_yaml = rs::swarm::trajectory_to_yaml(spec.trajectory);
  if (a.resume || a.stop) {
    // A coordinator started again: the agents know the run; take it over or end it.
    const auto running = run_in_progress(*channel, spec.runtime.ready_timeout_s);
    if (!running) {
      spdlog::error("coordinator: no run in progress in swarm '{}' on domain {} (no agent reports one within {} s)",
                    spec.name, spec.dds.domain, spec.runtime.ready_timeout_s);
      return 4;
    }
    cmd.run_id = running->run_id;
    cmd.start_time = running->run_start_time;
    cmd.duration_s = running->run_duration_s;
    if (a.stop) {
      cmd.kind = rs::transport::CommandKind::Stop;
      channel->publish_command(cmd);
      spdlog::info("coordinator: stop sent to run {:016x}", cmd.run_id);
      rs::agent::sleep_until(rs::agent::steady_now() + 500'000'000);
      return 0;
    }
    channel->publish_command(cmd);
    spdlog::info("coordinator: resuming run {:016x} at t = {:.3f} s", cmd.run_id,
                 rs::transport::to_seconds(clock.now() - cmd.start_time));
  } else {
    // 1. Every agent up and hearing all its peers.
    const TimeNs t0 = rs::agent::steady_now();
    TimeNs last_report = t0;
    // When each agent was first seen up, and first seen hearing all its peers (steady clock:
    // one clock for every process on the host, so `launch` can measure discovery from its start).
    std::map<std::string, TimeNs> seen, ready;
    while (true) {
      if (rs::swarm::g_stop_requested) return 130;
      probes.step();
      const auto statuses = channel->statuses();
      const TimeNs seen_at = rs::agent::steady_now();
      health.beat(seen_at);
      for (const auto& st : statuses) {
        seen.emplace(st.robot_id, seen_at);
        if (st.phase == rs::transport::AgentPhase::Ready) ready.emplace(st.robot_id, seen_at);
      }
      const std::string waiting = missing(spec, statuses, graph);
      if (waiting.empty()) break;
      const TimeNs now = rs::agent::steady_now();
      if (rs::transport::to_seconds(now - t0) > spec.runtime.ready_timeout_s) {
        spdlog::error("coordinator: agents not ready after {} s: {}", spec.runtime.ready_timeout_s, waiting);
        return 4;
      }
      if (now - last_report > 2'000'000'000) {
        spdlog::info("coordinator: waiting for {}", waiting);
        last_report = now;
      }
      rs::agent::sleep_until(now + kProbePeriodReady, &rs::swarm::g_stop_requested);
    }
    const TimeNs all_ready = rs::agent::steady_now();
    spdlog::info("coordinator: all {} agents ready after {:.3f} s", spec.robots.size(), rs::transport::to_seconds(all_ready - t0));
    timeline = {{"coordinator_start_steady_ns", t0}, {"all_ready_steady_ns", all_ready},
                {"discovery_mode", rs::transport::to_string(spec.dds.discovery.mode)}};
    for (const auto& [id, at] : seen) timeline["agents"][id]["first_seen_steady_ns"] = at;
    for (const auto& [id, at] : ready) timeline["agents"][id]["ready_steady_ns"] = at;

    // 2. The clocks (docs/hosts.md, "Clock check"): a trusted estimate of every agent's offset,
    // each within clock.tolerance, or no run.
    const TimeNs clock_deadline = rs::agent::steady_now() + rs::transport::from_seconds(kClockCheckTimeout_s);
    while (!probes.check().untrusted().empty() && rs::agent::steady_now() < clock_deadline && !rs::swarm::g_stop_requested) {
      rs::agent::sleep_until(rs::agent::steady_now() + kProbePeriodReady, &rs::swarm::g_stop_requested);
      probes.step();
    }
    probes.collect();
    if (rs::swarm::g_stop_requested) return 130;
    const auto untrusted = probes.check().untrusted();
    const auto refusals = probes.check().refusals();
    write_coordinator_json(a.out, timeline, spec, probes.check(), *channel, !untrusted.empty() || !refusals.empty());
    if (!untrusted.empty()) {
      spdlog::error("coordinator: refusing to start: no clock estimate of {} after {} s (its answers to the clock probe "
                    "did not arrive: an agent of an older robosync, or a network that drops them)",
                    fmt::join(untrusted, ", "), kClockCheckTimeout_s);
      return kClockRefused;
    }
    for (const auto& line : refusals) spdlog::error("coordinator: refusing to start: {}", line);
    if (!refusals.empty()) return kClockRefused;
    const auto c = probes.check().swarm_json();
    spdlog::info("coordinator: clocks checked: largest offset {:.0f} us, within clock.tolerance {:.0f} us",
                 c["max_clock_offset_us"].get<double>(), c["tolerance_us"].get<double>());

    // 3. The start command: a common start time and the trajectory's definition.
    std::random_device rd;
    cmd.run_id = (static_cast<std::uint64_t>(rd()) << 32U) | rd();
    clock.resync();
    cmd.start_time = clock.now() + rs::transport::from_seconds(spec.runtime.start_delay_s);
    channel->publish_command(cmd);
    spdlog::info("coordinator: run {:016x} starts in {} s for {} s", cmd.run_id, spec.runtime.start_delay_s, spec.duration_s);
  }

  // 4. Stream q_d and watch the swarm (and its clocks, at a low rate).
  const auto trajectory = rs::swarm::make_trajectory(spec.trajectory, n);
  auto sample = trajectory->make_sample();
  rs::transport::DesiredMessage d;
  const TimeNs period = rs::transport::from_seconds(spec.control_period_s);
  const long last = std::lround(cmd.duration_s / spec.control_period_s);
  const TimeNs start_mono = clock.to_monotonic(cmd.start_time);
  const TimeNs now0 = rs::agent::steady_now();
  const long first = now0 > start_mono ? static_cast<long>((now0 - start_mono) / period) + 1 : 0;
  const long report_every = std::max(1L, std::lround(1.0 / spec.control_period_s));
  // An agent is lost when its status stops for longer than the lease (and a few status periods):
  // reported at once, and again when it comes back or restarts (a new incarnation).
  const double lost_after = std::max(spec.dds.lease_s, 3.0 * spec.runtime.status_period_s) + 0.05;
  const long watch_every = std::max(1L, std::lround(spec.runtime.status_period_s / spec.control_period_s));
  const long probe_every = std::max(1L, std::lround(spec.clock.probe_period_s / spec.control_period_s));
  const long desired_every = spec.desired_every();
  std::set<std::string> lost;
  std::map<std::string, std::uint64_t> incarnations;
  std::uint64_t impersonating = 0;
  auto watch = [&](TimeNs now, bool report, double t) {
    health.beat(now);
    // At once the first time, then at most once a second: a robot that keeps at it is one story.
    if (const auto dropped = channel->dropped_impersonating(); dropped > impersonating && (impersonating == 0 || report)) {
      spdlog::warn("coordinator: {} statuses or clock answers dropped by t = {:.2f} s: they named another robot than "
                   "the one whose partition they came by (a robot speaking for another; docs/security.md)", dropped, t);
      impersonating = dropped;
    }
    const auto statuses = channel->statuses();
    double worst_sync = 0.0;
    std::uint64_t overruns = 0;
    int running = 0;
    for (const auto& r : spec.robots) {
      const auto it = std::find_if(statuses.begin(), statuses.end(), [&](const auto& s) { return s.robot_id == r.id; });
      if (it == statuses.end()) continue;
      const bool fresh = rs::transport::to_seconds(now - it->time) < lost_after;
      if (!fresh && lost.insert(r.id).second) spdlog::warn("coordinator: agent {} lost at t = {:.2f} s (no status for {:.2f} s)", r.id, t, lost_after);
      if (fresh && lost.erase(r.id) > 0) spdlog::info("coordinator: agent {} is back at t = {:.2f} s", r.id, t);
      auto& inc = incarnations[r.id];
      if (inc != 0 && inc != it->incarnation) spdlog::info("coordinator: agent {} restarted (new process) at t = {:.2f} s", r.id, t);
      inc = it->incarnation;
      if (fresh) {
        ++running;
        worst_sync = std::max(worst_sync, it->sync_error);
        overruns += it->overruns;
      }
    }
    if (report) {
      spdlog::info("coordinator: t = {:6.2f} s  agents {}/{}  sync error (agents' view) {:.3e} rad  overruns {}", t, running,
                   spec.robots.size(), worst_sync, overruns);
    }
  };
  // The stream's cost to the coordinator (coordinator.json "stream"): it sends one desired sample
  // to every agent, so it grows with N where an agent's grows with its degree (docs/scale.md).
  const double stream_cpu0 = rs::swarm::process_cpu_s();
  const TimeNs stream_wall0 = rs::agent::steady_now();
  std::uint64_t desired_sent = 0;
  for (long k = first; k <= last && !rs::swarm::g_stop_requested; ++k) {
    const TimeNs at = cmd.start_time + k * period;
    rs::agent::sleep_until(start_mono + k * period, &rs::swarm::g_stop_requested);
    // runtime.desired_period: every agent wakes for each desired sample and the coordinator sends
    // one per agent, so a slower stream is N fewer sends and N fewer wake-ups per skipped step.
    if (k % desired_every == 0 || k == first) {
      if (ros2_input) {
        ros2_input->evaluate(at, *trajectory, static_cast<double>(k) * spec.control_period_s, sample);
      } else {
        trajectory->evaluate(static_cast<double>(k) * spec.control_period_s, sample);
      }
      d.sequence = static_cast<std::uint64_t>(k + 1);
      d.source_time = at;
      d.q = sample.pos;
      d.qd = sample.vel;
      d.qdd = sample.acc;
      channel->publish_desired(d);
      ++desired_sent;
    }
    if (k % watch_every == 0) clock.resync();
    if (k % probe_every == 0) {
      probes.step();
      for (const auto& line : probes.check().news(static_cast<double>(k) * spec.control_period_s)) {
        spdlog::warn("coordinator: {}", line);
      }
    }
    if (k % watch_every == 0) watch(clock.now(), k % report_every == 0 && k > 0,
                                    static_cast<double>(k) * spec.control_period_s);
  }

  timeline["stream"] = {{"cpu_s", rs::swarm::process_cpu_s() - stream_cpu0},
                        {"wall_s", rs::transport::to_seconds(rs::agent::steady_now() - stream_wall0)},
                        {"desired_sent", desired_sent},
                        {"desired_every", desired_every}};

  // 5. The end: wait briefly for the agents to finish, then say stop (for any that did not).
  const TimeNs end_wait = rs::agent::steady_now() + 3'000'000'000;
  while (!rs::swarm::g_stop_requested && rs::agent::steady_now() < end_wait) {
    const auto statuses = channel->statuses();
    const bool all_done = std::all_of(spec.robots.begin(), spec.robots.end(), [&](const auto& r) {
      return std::any_of(statuses.begin(), statuses.end(), [&](const auto& s) {
        return s.robot_id == r.id && s.run_id == cmd.run_id && s.phase == rs::transport::AgentPhase::Done;
      });
    });
    if (all_done) break;
    rs::agent::sleep_until(rs::agent::steady_now() + 50'000'000);
  }
  cmd.kind = rs::transport::CommandKind::Stop;
  channel->publish_command(cmd);
  probes.collect();
  write_coordinator_json(a.out, timeline, spec, probes.check(), *channel, true);
  spdlog::info("coordinator: run {:016x} {}", cmd.run_id, rs::swarm::g_stop_requested ? "interrupted: stop sent" : "complete");
  if (ros2_input) {
    spdlog::info("coordinator: ROS 2 trajectories: {} received, {} followed, {} refused", ros2_input->received(),
                 ros2_input->accepted(), ros2_input->refused());
  }
  // Reliable delivery of the stop needs the participant alive for a moment.
  rs::agent::sleep_until(rs::agent::steady_now() + 200'000'000);
  return rs::swarm::g_stop_requested ? 130 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"robosync-coordinator: starts, feeds and watches a swarm of robosync agents"};
  Args a;
  app.add_option("--swarm", a.swarm, "swarm YAML file")->required()->check(CLI::ExistingFile);
  app.add_option("--domain", a.domain, "override the swarm file's DDS domain")->check(CLI::Range(0, 232));
  app.add_option("--lease", a.lease, "override the swarm file's liveliness lease [s]")->check(CLI::PositiveNumber);
  app.add_option("--middleware", a.middleware, "override the swarm file's DDS implementation")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  app.add_option("--ready-timeout", a.ready_timeout, "give up waiting for the agents after [s]")->check(CLI::PositiveNumber);
  app.add_option("--out", a.out, "write coordinator.json (when each agent was seen and ready) to this directory")
      ->check(CLI::ExistingDirectory);
  auto* resume = app.add_flag("--resume", a.resume, "take over the run the agents are in (after a coordinator was lost)");
  app.add_flag("--stop", a.stop, "stop the run the agents are in, then exit")->excludes(resume);
  // Tests of clock errors only: refused unless ROBOSYNC_TESTING=1 (rs::swarm::injected_clock_offset).
  app.add_option("--inject-clock-offset", a.inject_clock_offset_s)->group("");
  CLI11_PARSE(app, argc, argv);

  return rs::swarm::guarded_main("coordinator", [&] { return run(a); });
}
