// robosync launch: the coordinator and one agent process per robot on this machine (deploy/).
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "robosync/deploy/launch.hpp"
#include "robosync/lab/report.hpp"

namespace robosync::cli::commands {

using namespace deploy;
using namespace lab;

void add_launch(CLI::App& app, Result& result) {
  struct Args {
    deploy::LaunchOptions launch;
    bool report = false;
    bool coordinator = false, no_coordinator = false;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("launch", "run the swarm as separate processes on DDS: a coordinator and one agent per robot");
  cmd->add_option("swarm", a->launch.file, "swarm YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->launch.out, "output directory")->required();
  cmd->add_option("--domain", a->launch.domain, "override the swarm file's DDS domain")->check(CLI::Range(0, 232));
  cmd->add_option("--middleware", a->launch.middleware,
                  "run the coordinator and every agent on this DDS implementation (overrides the swarm file)")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  cmd->add_flag("--no-plots", a->launch.no_plots, "do not render DIR/errors.png");
  cmd->add_option("--robots", a->launch.robots,
                  "a launch per host (docs/hosts.md): start only these robots' agents here (comma-separated ids)")
      ->delimiter(',');
  auto* with = cmd->add_flag("--coordinator", a->coordinator, "this host runs the coordinator (with --robots: on exactly one host)");
  cmd->add_flag("--no-coordinator", a->no_coordinator, "this host does not run the coordinator")->excludes(with);
  cmd->add_flag("--report", a->report, "also write DIR/report.html and DIR/report.md (robosync report)");
  cmd->callback([a, &result] {
    if (a->coordinator || a->no_coordinator) a->launch.coordinator = a->coordinator;
    const auto r = deploy::launch(a->launch);
    result.exit_code = r.exit_code;
    if (result.exit_code != 0) return;
    const auto out = std::filesystem::absolute(a->launch.out);
    if (!r.summarized) {
      // This host's part of the swarm: the summary and report come from every host's folder.
      std::cout << "results: " << out.string() << " (per robot <id>.csv, <id>.json, <id>.log); merge the hosts' folders "
                << "with: robosync summarize " << out.string() << " DIR2 ...\n";
      return;
    }
    if (a->report) lab::write_report(out);
    std::cout << "results: " << out.string() << " (summary.json, errors.png, and per robot <id>.csv, <id>.json, <id>.log)\n";
  });
}

}  // namespace robosync::cli::commands
