// robosync compose: the swarm as docker-compose services (deploy/, docs/docker.md).
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "robosync/deploy/compose.hpp"

namespace robosync::cli::commands {

using namespace swarm;
using namespace deploy;

namespace fs = std::filesystem;

void add_compose(CLI::App& app, Result& result) {
  auto a = std::make_shared<deploy::ComposeRunOptions>();
  auto* cmd = app.add_subcommand("compose",
                                 "write the swarm as docker-compose services (coordinator and one container per robot, each its "
                                 "own host); --run also runs it and writes the summary");
  cmd->add_option("swarm", a->file, "swarm YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "folder for compose.yaml, swarm.yaml and the results (mounted into every container)")->required();
  cmd->add_option("--subnet", a->options.subnet, "IPv4 subnet of the swarm's network; the containers get fixed addresses in it")
      ->capture_default_str();
  cmd->add_option("--image", a->options.image, "the robosync image (docker/build-images.sh)")->capture_default_str();
  cmd->add_option("--project", a->options.project, "docker-compose project name (default: from the swarm name)");
  cmd->add_option("--domain", a->options.domain, "override the swarm file's DDS domain")->check(CLI::Range(0, 232));
  cmd->add_option("--cgroup-parent", a->cgroup_parent,
                  "PREFIX: container k runs under the cgroup PREFIX<k>, each weighing as one host process; none: the "
                  "engine's default; auto: /robosync-host<k> where the engine uses the cgroupfs driver")
      ->capture_default_str();
  cmd->add_flag("--run", a->run, "bring the swarm up, wait for its end, keep each container's log, take it down, summarize");
  cmd->add_flag("--no-plots", a->no_plots, "with --run: do not render DIR/errors.png");
  cmd->add_option("--timeout", a->timeout_s, "with --run: stop the run after this many seconds (default: ready timeout + duration + 60 s)")
      ->check(CLI::PositiveNumber);
  cmd->callback([a, &result] {
    const auto r = deploy::compose(*a);
    result.exit_code = r.exit_code;
    const std::string compose_file = (r.out / "compose.yaml").string();
    if (!a->run) {
      std::cout << "wrote " << compose_file << " and " << (r.out / "swarm.yaml").string() << "\n"
                << "run:     docker-compose -p " << r.plan.project << " -f " << compose_file << " up\n"
                << "summary: robosync summarize " << r.out.string() << "\n"
                << "down:    docker-compose -p " << r.plan.project << " -f " << compose_file << " down\n";
    } else if (r.exit_code == 0) {
      std::cout << "results: " << r.out.string() << " (summary.json, errors.png, and per robot <id>.csv, <id>.json, <id>.log)\n";
    }
  });
}

}  // namespace robosync::cli::commands
