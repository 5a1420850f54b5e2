// Agents that drive arms they do not simulate (docs/hardware.md): robosync-robot processes
// speaking ros2_control's topics, started by `robosync launch` or by hand, beside agents that
// simulate their own arms; a driver killed mid-run. Real processes on real DDS, domains 215-219.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "process_util.hpp"

namespace robosync::testing {
namespace {

const fs::path kSource = ROBOSYNC_SOURCE_DIR;

/// config/external-hardware.yaml (arm1 simulated, arm2 and arm3 behind robot processes) or, with
/// `all_simulated`, the same swarm with every arm simulated: 1 kHz as shipped, `duration` s, on `domain`.
fs::path hardware_swarm(const fs::path& dir, const std::string& name, int domain, double duration, bool all_simulated) {
  std::string text = slurp(kSource / "config/external-hardware.yaml");
  auto replace = [&](const std::string& from, const std::string& to) {
    for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
      text.replace(at, from.size(), to);
    }
  };
  replace("name: external-hardware", "name: " + unique_name(name));
  replace("duration: 10.0", "duration: " + std::to_string(duration));
  if (all_simulated) {
    replace("hardware: ros2_control", "hardware: sim");
    replace("      robot_process: true\n", "");
    for (const char* block : {"      ros2_control:\n        joints: [shoulder, elbow]       # the driver's names; matched by name, not by order\n"
                              "        measurement_timeout: 0.01       # s: older, and the agent trips its safe stop\n",
                              "      ros2_control:\n        joint_states: /arm3/joint_states\n"
                              "        commands: /arm3/forward_effort_controller/commands\n"}) {
      const auto at = text.find(block);
      EXPECT_NE(at, std::string::npos) << block;
      if (at != std::string::npos) text.erase(at, std::string(block).size());
    }
  } else {
    // Each run's drivers on topics of their own: two test runs on one machine never cross.
    std::string ns = unique_name(name);
    std::replace(ns.begin(), ns.end(), '-', '_');  // a ROS 2 name token
    replace("joints: [shoulder, elbow]", "joints: [shoulder, elbow]\n        joint_states: /" + ns + "_arm2/js\n"
            "        commands: /" + ns + "_arm2/cmd");
    // On this shared machine, with other tests running beside, a process can stall for 10 ms
    // (seen: a measurement 10.04 ms old tripped arm2 in a full ctest run); the tests give their
    // drivers the agents' own peer timeout instead (agent.peer_timeout, 0.05 s).
    replace("measurement_timeout: 0.01 ", "measurement_timeout: 0.05 ");
    replace("joint_states: /arm3/joint_states", "measurement_timeout: 0.05\n        joint_states: /" + ns + "_arm3/js");
    replace("commands: /arm3/forward_effort_controller/commands", "commands: /" + ns + "_arm3/cmd");
  }
  text += "\ndds: {domain: " + std::to_string(domain) + ", lease: 0.2}\nruntime: {ready_timeout: 30, start_delay: 0.3}\n";
  const fs::path f = dir / (name + ".yaml");
  std::ofstream(f) << text;
  return f;
}

nlohmann::json launched(const fs::path& file, const fs::path& run, int domain, const fs::path& log) {
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", run.string(), "--domain", std::to_string(domain), "--no-plots"}, log);
  EXPECT_EQ(launch.wait(150), 0) << launch.output();
  return read_json(run / "summary.json");
}

TEST(HardwareProcesses, ASwarmWithArmsBehindRobotProcessesConvergesLikeTheAllSimulatedOne) {
  const auto out = fresh_dir("hw-launch");
  const double duration = 6.0;
  const auto simulated = launched(hardware_swarm(out, "hw-sim", 215, duration, true), out / "sim", 215, out / "sim.log");
  const auto external = launched(hardware_swarm(out, "hw-ext", 216, duration, false), out / "ext", 216, out / "ext.log");
  ASSERT_TRUE(external.contains("robots")) << slurp(out / "ext.log");
  // The driven arms' logs hold their drivers' measurements, which lag by the measurement's age:
  // the swarm can end apart by up to |q̇| · age beyond the 1 mrad floor (as in the kill test
  // below; seen in a clean-clone run: 3.9 mrad with a 12.2 ms age spike). |q̇| at most that of
  // external-hardware.yaml's q_d, joint 1: 0.5 rad at 0.25 Hz.
  double age_max_s = 0.0;
  for (const char* id : {"arm2", "arm3"}) {
    const auto r = read_json(out / "ext" / (std::string(id) + ".json"));
    age_max_s = std::max(age_max_s, 1e-6 * r["hardware"]["measurement_age_us"]["max"].get<double>());
  }
  const double lag_bound = 1e-3 + 0.5 * 2.0 * M_PI * 0.25 * age_max_s;
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    const auto& e = external["robots"][id];
    const auto& s = simulated["robots"][id];
    std::printf("%s: final sync %.3g (all simulated %.3g), rms tracking %.3g (%.3g)\n", id, e["final_sync_error"].get<double>(),
                s["final_sync_error"].get<double>(), e["rms_tracking_error"].get<double>(), s["rms_tracking_error"].get<double>());
    // Within the factors docs/hardware.md states: the driver adds up to a period of measurement
    // age and one of command delay, which the coupling and PD+ absorb at these gains.
    EXPECT_LT(e["final_sync_error"].get<double>(), std::max(3.0 * s["final_sync_error"].get<double>(), lag_bound))
        << id << ": the driven arms' measurement age reached " << 1e3 * age_max_s << " ms";
    EXPECT_LT(e["rms_tracking_error"].get<double>(), 1.5 * s["rms_tracking_error"].get<double>()) << id;
    EXPECT_FALSE(e["safe_stop"]["tripped"].get<bool>()) << id;
  }
  for (const char* id : {"arm2", "arm3"}) {
    const auto r = read_json(out / "ext" / (std::string(id) + ".json"));
    const auto& hw = r["hardware"];
    ASSERT_EQ(hw["type"], "ros2_control") << id;
    const auto steps = r["steps"].get<double>();
    // Arrived: taken by a step, or replaced by a newer one first (driver and agent are not in phase).
    EXPECT_GT(hw["received"].get<double>() + hw["superseded"].get<double>(), 0.9 * steps) << id << ": a JointState per step, nearly";
    EXPECT_GT(hw["received"].get<double>(), 0.5 * steps) << id;
    EXPECT_EQ(hw["stale_steps"].get<int>(), 0) << id;
    EXPECT_GT(hw["round_trips"].get<double>(), 0.3 * steps) << id << ": robosync-robot echoes the effort it applies";
    EXPECT_LT(hw["measurement_age_us"]["p50"].get<double>(), 5000.0) << id;
    std::printf("%s: measurement age p50 %.0f us p99 %.0f us max %.0f us; round trip p50 %.0f us p99 %.0f us\n", id,
                hw["measurement_age_us"]["p50"].get<double>(), hw["measurement_age_us"]["p99"].get<double>(),
                hw["measurement_age_us"]["max"].get<double>(), hw["round_trip_us"]["p50"].get<double>(),
                hw["round_trip_us"]["p99"].get<double>());
    const auto& rp = external["robots"][id]["robot_process"];
    EXPECT_GT(rp["pid"].get<int>(), 0) << id;
    EXPECT_TRUE(rp["died"].is_null()) << id;
    EXPECT_GT(rp["commands_received"].get<double>() + rp["commands_superseded"].get<double>(), 0.9 * steps) << id;
    std::printf("%s: robot process CPU %.2f s (%.1f %% of a core)\n", id, rp["cpu_s"].get<double>(),
                100.0 * rp["cpu_per_wall"].get<double>());
  }
  EXPECT_EQ(external["robots"]["arm1"]["hardware"]["type"], "sim");
}

TEST(HardwareProcesses, AKilledRobotProcessTripsItsAgentsSafeStopAndTheSwarmDropsIt) {
  const auto out = fresh_dir("hw-kill");
  const auto file = hardware_swarm(out, "hw-kill", 217, 6.0, false);
  std::vector<std::unique_ptr<Process>> robots, agents;
  for (const char* id : {"arm2", "arm3"}) {
    robots.push_back(std::make_unique<Process>(ROBOSYNC_ROBOT_BIN, std::vector<std::string>{"--swarm", file.string(), "--robot", id,
                                                                                           "--out", out.string()},
                                               out / (std::string(id) + ".robot.log")));
  }
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    agents.push_back(std::make_unique<Process>(ROBOSYNC_AGENT_BIN, std::vector<std::string>{"--swarm", file.string(), "--robot", id,
                                                                                           "--out", out.string()},
                                               out / (std::string(id) + ".log")));
  }
  Process coordinator(ROBOSYNC_COORDINATOR_BIN, {"--swarm", file.string(), "--out", out.string()}, out / "coordinator.log");
  ASSERT_TRUE(coordinator.wait_for_output("starts in", 40)) << coordinator.output() << agents[1]->output();
  std::this_thread::sleep_for(std::chrono::milliseconds(2800));
  robots[0]->kill(SIGKILL);
  const std::int64_t killed_at = monotonic_ns();
  for (auto& a : agents) ASSERT_EQ(a->wait(40), 0) << a->output();
  robots[1]->kill(SIGTERM);
  EXPECT_EQ(robots[1]->wait(10), 0) << robots[1]->output();

  const auto arm2 = read_json(out / "arm2.json");
  const double kill_t = static_cast<double>(killed_at - arm2["start_time_ns"].get<std::int64_t>()) * 1e-9;
  ASSERT_TRUE(arm2["safe_stop"]["tripped"].get<bool>()) << arm2.dump(2);
  EXPECT_EQ(arm2["safe_stop"]["reason"], "measurement_stale");
  const double tripped_after = arm2["safe_stop"]["t"].get<double>() - kill_t;
  std::printf("arm2's safe stop %.1f ms after its driver was killed\n", 1e3 * tripped_after);
  // The bound docs/hardware.md states: the measurement timeout (50 ms here) plus a control
  // period, plus 50 ms of scheduling on this shared machine.
  EXPECT_GT(tripped_after, 0.0);
  EXPECT_LE(tripped_after, 0.050 + 0.001 + 0.05);
  EXPECT_NE(arm2["hardware"]["problem"].get<std::string>().find("ms old"), std::string::npos) << arm2["hardware"].dump(2);
  EXPECT_NE(agents[1]->output().find("measurement_stale"), std::string::npos) << agents[1]->output();
  // Its peers drop it as they drop a dead agent (it no longer publishes), and go on together.
  for (const char* id : {"arm1", "arm3"}) {
    const auto r = read_json(out / (std::string(id) + ".json"));
    EXPECT_TRUE(r["completed"].get<bool>()) << id;
    EXPECT_FALSE(r["safe_stop"]["tripped"].get<bool>()) << id;
    double left = -1;
    for (const auto& e : r["peer_events"]) {
      if (e["peer"] == "arm2" && e["event"] == "left" && e["t"].get<double>() > 1.0) left = e["t"].get<double>();
    }
    ASSERT_GT(left, 0) << id << ": " << r["peer_events"].dump();
    EXPECT_LE(left - arm2["safe_stop"]["t"].get<double>(), 0.05 + 0.001 + 0.05) << id << ": within its peer timeout";
  }
  // arm3's log holds its driver's measurement, which lags the arm by the measurement's age: the
  // two end apart by up to |q̇| · age (docs/hardware.md, "Measured") beyond the 1 mrad an
  // all-simulated pair settles within. |q̇| at most that of external-hardware.yaml's q_d, joint 1:
  // 0.5 rad at 0.25 Hz. (A bound of 1 mrad alone failed 2 runs in 4: 1.06 and 2.01 mrad.)
  const double peak_speed = 0.5 * 2.0 * M_PI * 0.25;
  const double age_max_s = 1e-6 * read_json(out / "arm3.json")["hardware"]["measurement_age_us"]["max"].get<double>();
  EXPECT_LT(max_q_difference(out / "arm1.csv", out / "arm3.csv", 2, 5.0, 6.1), 1e-3 + peak_speed * age_max_s)
      << "arm3's measurement age reached " << 1e3 * age_max_s << " ms";
  const auto arm3_robot = read_json(out / "arm3.robot.json");
  EXPECT_GT(arm3_robot["commands_received"].get<int>(), 4000);
}

}  // namespace
}  // namespace robosync::testing
