#include "commands.hpp"

namespace robosync::cli::commands {

CLI::App& experiment_group(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](const CLI::App* a) { return a->get_name() == "experiment"; })) {
    return *sub;
  }
  auto* group = app.add_subcommand("experiment", "paper reproductions and studies (each writes CSV, PNG and summary.json)");
  group->require_subcommand(1);
  return *group;
}

}  // namespace robosync::cli::commands
