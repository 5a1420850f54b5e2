#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "commands.hpp"
#include "robosync/cli/swarm_spec.hpp"

namespace robosync::cli::commands {

void add_validate(CLI::App& app, Result& result) {
  auto file = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("validate", "check a swarm file and print what it describes");
  cmd->add_option("swarm", *file, "swarm YAML file")->required()->check(CLI::ExistingFile);
  cmd->callback([file, &result] {
    const SwarmSpec s = load_swarm_file(*file);
    const auto graph = make_coupling_graph(s);
    std::cout << fmt::format(
        "{}: swarm '{}' is valid: {} robots with {} joints, {} coupling ({} directed edges, cond(M_c) = {:.3g}), "
        "{} trajectory, {} s at {} s period\n",
        *file, s.name, s.robots.size(), s.dof(), s.coupling.topology, graph.edges().size(), graph.condition_number(),
        s.trajectory.type, s.duration_s, s.control_period_s);
    result.exit_code = 0;
  });
}

}  // namespace robosync::cli::commands
