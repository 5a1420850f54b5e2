#pragma once

// A small valid swarm file's text for tests that edit one section of it: two-joint SCARA arms of
// seed B under PD+, all-to-all coupling, a quintic move. Line 7 is `robots:`; the robots'
// lines follow, then `coupling:` and `trajectory:`, so a key appended at the end is on the line
// after the last robot's plus 3.

#include <string>

namespace robosync::test_support {

/// `robots`: the lines of the robots list, each ending in '\n'.
inline std::string small_swarm(const std::string& name, const std::string& robots) {
  return "name: " + name +
         "\ncontrol_period: 0.002\nduration: 1.0\ndefaults:\n  plant: {type: seed_b_scara}\n"
         "  controller: {type: pdplus, kp: 100, kd: 20}\nrobots:\n" +
         robots +
         "coupling: {topology: all-to-all, gain: 0.2}\n"
         "trajectory: {type: quintic, start: [0, 0], goal: [1.0, 0.5], move_time: 2.0}\n";
}

/// arm1 and arm2, each on `host` when it is not empty.
inline std::string two_robots(const std::string& arm1_host = "", const std::string& arm2_host = "") {
  auto robot = [](const char* id, const std::string& host, const char* q) {
    return std::string("  - id: ") + id + "\n" + (host.empty() ? "" : "    host: " + host + "\n") + "    initial: {q: " + q + "}\n";
  };
  return robot("arm1", arm1_host, "[0.1, -0.1]") + robot("arm2", arm2_host, "[-0.1, 0.05]");
}

}  // namespace robosync::test_support
