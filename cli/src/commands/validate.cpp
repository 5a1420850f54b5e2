#include <fmt/format.h>
#include <fmt/ranges.h>

#include <iostream>
#include <memory>
#include <set>
#include <string>

#include "commands.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::cli::commands {

using namespace swarm;

namespace {

/// "2" for a uniform swarm, "2/3" for a task-space swarm mixing arms.
std::string joints(const SwarmSpec& s) {
  std::set<int> counts;
  for (const auto& r : s.robots) counts.insert(r.dof());
  std::string out;
  for (const int n : counts) out += (out.empty() ? "" : "/") + std::to_string(n);
  return out;
}

}  // namespace

void add_validate(CLI::App& app, Result& result) {
  auto file = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("validate", "check a swarm file and print what it describes");
  cmd->add_option("swarm", *file, "swarm YAML file")->required()->check(CLI::ExistingFile);
  cmd->callback([file, &result] {
    const SwarmSpec s = load_swarm_file(*file);
    const auto graph = make_coupling_graph(s);
    std::cout << fmt::format(
        "{}: swarm '{}' is valid: {} robots with {} joints, {}-space {} coupling ({} directed edges, cond(M_c) = "
        "{:.3g}), {} trajectory, {} s at {} s period\n",
        *file, s.name, s.robots.size(), joints(s), control::to_string(s.coupling.space), s.coupling.topology, graph.edges().size(), graph.condition_number(),
        s.trajectory.type, s.duration_s, s.control_period_s);
    // The arms behind a driver (docs/hardware.md): where the agent expects it.
    for (int i = 0; i < static_cast<int>(s.robots.size()); ++i) {
      const auto& r = s.robots[static_cast<std::size_t>(i)];
      if (!r.plant.external()) continue;
      const auto rc = s.ros2_control(i);
      std::cout << fmt::format("  {}: hardware ros2_control: JointState from {}, effort to {}, joints {}{}\n", r.id,
                               rc.joint_states, rc.commands, fmt::join(rc.joints, ", "),
                               r.plant.robot_process ? " (launch starts robosync-robot for it)" : "");
    }
    result.exit_code = 0;
  });
}

}  // namespace robosync::cli::commands
