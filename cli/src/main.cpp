// robosync: the command-line front end. Subcommands are thin (cli/src/commands/): parse, call the
// library, report. Errors end here with one clear line and an exit status.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "commands/commands.hpp"
#include "robosync/swarm/process_main.hpp"
#include "robosync/swarm/swarm_spec.hpp"

int main(int argc, char** argv) {
  namespace cmd = robosync::cli::commands;
  CLI::App app{"robosync: distributed synchronization of robot manipulators"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "robosync 0.1.0");

  robosync::swarm::log_to_stderr("robosync");
  cmd::Result result;
  cmd::add_validate(app, result);
  cmd::add_sim(app, result);
  cmd::add_launch(app, result);
  cmd::add_experiment_scara_deadband(app, result);
  cmd::add_redundant_nullspace(app, result);
  cmd::add_latency(app, result, argc, argv);
  cmd::add_scale(app, result, argc, argv);
  cmd::add_sweep(app, result, argc, argv);
  cmd::add_report(app, result);
  cmd::add_compose(app, result);
  cmd::add_summarize(app, result);
  cmd::add_security(app, result);
  cmd::add_urdf(app, result);
  cmd::add_replay(app, result);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const robosync::swarm::SwarmFileError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return result.exit_code;
}
