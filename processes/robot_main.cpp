// robosync-robot: a simulated arm behind ros2_control's topics, like a real driver
// (docs/hardware.md). It steps one robot's plant from the swarm file in real time, publishes
// sensor_msgs/msg/JointState on the robot's joint_states topic every period (stamped with this
// host's clock, as a ROS 2 driver stamps with its ROS time) and applies the newest
// std_msgs/msg/Float64MultiArray effort command from its commands topic, held until the next.
// Before its first command, and once commands stop for `command_timeout`, its brake holds the
// arm still (what a real arm's drive does when nothing commands it). Runs until SIGINT/SIGTERM
// or --duration.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "robosync/agent/realtime.hpp"
#include "robosync/plants/simulator.hpp"
#include "robosync/swarm/dds_config.hpp"
#include "robosync/swarm/health_file.hpp"
#include "robosync/swarm/log_writer.hpp"
#include "robosync/swarm/measure.hpp"
#include "robosync/swarm/process_main.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/transport/dds_factory.hpp"

namespace {

namespace rs = robosync;
using rs::transport::TimeNs;

struct Args {
  std::string swarm;
  std::string robot;
  std::string out = ".";
  std::optional<int> domain;
  std::optional<std::string> middleware;
  std::optional<double> period_s;
  double duration_s = 0.0;
};

int run(const Args& a) {
  rs::swarm::SwarmSpec spec = rs::swarm::load_swarm_file(a.swarm);
  if (a.domain) spec.dds.domain = *a.domain;
  const int me = spec.index_of(a.robot);
  if (me < 0) {
    spdlog::error("robot: no robot '{}' in {}", a.robot, a.swarm);
    return 2;
  }
  const auto& robot = spec.robots[static_cast<std::size_t>(me)];
  const std::string tag = "robot " + robot.id;
  if (!robot.plant.external()) {
    spdlog::error("{}: its plant has hardware: sim (its agent simulates it); robosync-robot drives hardware: ros2_control arms", tag);
    return 2;
  }
  const auto rc = spec.ros2_control(me);
  const auto middleware = rs::swarm::middleware_for(spec, me, a.middleware);
  const auto dds = rs::transport::ros2::ros2_participant_config(rs::swarm::dds_config(spec, robot.id));
  const auto node = rs::transport::ros2::swarm_node(spec.name, robot.id + "_driver");
  auto states = rs::transport::ros2::make_joint_state_writer(middleware, dds, "robosync-robot-" + robot.id, node,
                                                             rs::transport::ros2::dds_topic(rc.joint_states), rc.joints);
  auto commands = rs::transport::ros2::make_float64_array_reader(middleware, dds, "robosync-robot-cmd-" + robot.id, node,
                                                                 rs::transport::ros2::dds_topic(rc.commands));
  rs::plants::PlantSimulator plant(rs::swarm::make_plant(robot.plant), rs::plants::JointState{robot.q0, robot.qd0},
                                   spec.integration_substeps);
  const int n = robot.dof();
  const rs::swarm::Vector gain = plant.model().input_gain();
  const double period_s = a.period_s.value_or(spec.control_period_s);
  const TimeNs period = rs::transport::from_seconds(period_s);
  const TimeNs command_timeout = rs::transport::from_seconds(rc.command_timeout_s);
  spdlog::info("{}: pid {} on {} DDS domain {}: JointState on {} every {} ms, effort commands from {} (joints {})", tag, ::getpid(),
               rs::transport::to_string(middleware), spec.dds.domain, rc.joint_states, 1e3 * period_s, rc.commands,
               fmt::join(rc.joints, ", "));

  rs::transport::ros2::Float64ArrayMessage cmd;
  cmd.data.setZero(n);
  rs::swarm::Vector applied = rs::swarm::Vector::Zero(n), u = rs::swarm::Vector::Zero(n);
  TimeNs command_at = 0;  // arrival of the command in force (CLOCK_MONOTONIC); 0: none yet
  bool braked = true;
  std::uint64_t steps = 0, overruns = 0, received = 0, superseded = 0, refused = 0, brake_engaged = 0, braked_steps = 0;
  std::uint64_t last_count = 0;
  const auto expected = static_cast<std::size_t>(std::max(1.0, std::min(1e7, (a.duration_s > 0 ? a.duration_s : 600.0) / period_s)));
  std::vector<double> lateness_ns, command_age_ns;
  lateness_ns.reserve(expected);
  command_age_ns.reserve(expected);
  rs::swarm::HealthFile health;
  const double cpu_begin = rs::swarm::process_cpu_s();
  const TimeNs start = rs::agent::steady_now();
  TimeNs last = start;
  for (long k = 1; !rs::swarm::g_stop_requested; ++k) {
    const TimeNs deadline = start + k * period;
    if (a.duration_s > 0 && rs::transport::to_seconds(deadline - start) > a.duration_s) break;
    rs::agent::sleep_until(deadline, &rs::swarm::g_stop_requested);
    const TimeNs now = rs::agent::steady_now();
    if (lateness_ns.size() < lateness_ns.capacity()) lateness_ns.push_back(static_cast<double>(now - deadline));
    while (commands->latest(cmd)) {
      // Two commands within one period: the older was never applied (a forward controller's way too).
      if (cmd.count > last_count + 1) superseded += cmd.count - last_count - 1;
      last_count = cmd.count;
      if (cmd.data.size() != n || !cmd.data.allFinite()) {
        if (refused++ == 0) {
          spdlog::warn("{}: command refused ({} entries{}; {} joints expected): the one in force stays", tag, cmd.data.size(),
                       cmd.data.allFinite() ? "" : ", not all finite", n);
        }
        continue;
      }
      ++received;
      applied = cmd.data;
      command_at = cmd.received;
    }
    const bool commanded = command_at != 0 && now - command_at <= command_timeout;
    if (commanded && braked) {
      braked = false;
      spdlog::info("{}: commanded: brake released", tag);
    } else if (!commanded && !braked) {
      braked = true;
      ++brake_engaged;
      spdlog::warn("{}: no command for {:.0f} ms: brake on, the arm held where it is", tag, 1e3 * rc.command_timeout_s);
    }
    if (braked) {
      ++braked_steps;
      applied.setZero();
      rs::plants::JointState held = plant.state();
      held.qd.setZero();
      plant.set_state(held);
    } else {
      if (command_age_ns.size() < command_age_ns.capacity()) command_age_ns.push_back(static_cast<double>(now - command_at));
      // The effort the arm gets, in the model's input: τ = K u.
      u = applied.cwiseQuotient(gain);
      const double dt = rs::transport::to_seconds(now - last);
      const int pieces = std::max(1, static_cast<int>(std::ceil(dt / period_s - 1e-9)));
      for (int i = 0; i < pieces; ++i) plant.advance(u, dt / pieces);
    }
    last = now;
    const auto& s = plant.state();
    states->publish(rs::agent::wall_now(), s.q, s.qd, applied);
    ++steps;
    if (k % std::max(1L, std::lround(0.1 / period_s)) == 0) health.beat(now);
    if (rs::agent::steady_now() > deadline + period) ++overruns;
  }
  const double cpu_s = rs::swarm::process_cpu_s() - cpu_begin;
  const double wall_s = rs::transport::to_seconds(rs::agent::steady_now() - start);
  nlohmann::json out = {
      {"robot", robot.id},
      {"pid", ::getpid()},
      {"middleware", rs::transport::to_string(middleware)},
      {"joint_states", rc.joint_states},
      {"commands", rc.commands},
      {"joints", rc.joints},
      {"period_s", period_s},
      {"steps", steps},
      {"overruns", overruns},
      {"wakeup_lateness_us", rs::swarm::distribution_us(lateness_ns)},
      {"commands_received", received},
      {"commands_superseded", superseded},
      {"commands_refused", refused},
      {"command_age_us", rs::swarm::distribution_us(command_age_ns)},
      {"brake_engaged", brake_engaged},
      {"braked_steps", braked_steps},
      {"cpu_s", cpu_s},
      {"wall_s", wall_s},
      {"cpu_per_wall", wall_s > 0 ? cpu_s / wall_s : 0.0},
  };
  std::filesystem::create_directories(a.out);
  const auto file = std::filesystem::path(a.out) / (robot.id + ".robot.json");
  if (const auto failed = rs::swarm::write_reserved(file, out.dump(2) + '\n'); !failed.empty()) {
    spdlog::error("{}: cannot write {}: {}", tag, file.string(), failed);
  }
  spdlog::info("{}: {} steps, {} overruns, {} commands, {:.2f} s CPU in {:.1f} s", tag, steps, overruns, received, cpu_s, wall_s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"robosync-robot: a simulated arm behind ros2_control's topics (JointState out, effort commands in)"};
  Args a;
  app.add_option("--swarm", a.swarm, "swarm YAML file")->required()->check(CLI::ExistingFile);
  app.add_option("--robot", a.robot, "the robot's id in the swarm file (its plant: hardware: ros2_control)")->required();
  app.add_option("--out", a.out, "where <id>.robot.json goes")->capture_default_str();
  app.add_option("--domain", a.domain, "override the swarm file's DDS domain")->check(CLI::Range(0, 232));
  app.add_option("--middleware", a.middleware, "override the swarm file's DDS implementation")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  app.add_option("--period", a.period_s, "publish and step every [s] (default: the swarm's control period)")
      ->check(CLI::PositiveNumber);
  app.add_option("--duration", a.duration_s, "stop after [s] (default: run until SIGINT/SIGTERM)")->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  return rs::swarm::guarded_main("robot " + a.robot, [&] { return run(a); });
}
