// robosync sweep: synchronization against delay, jitter or loss, sim and real DDS side by side
// (docs/impairment.md).
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "robosync/lab/report.hpp"
#include "robosync/lab/sweep.hpp"

namespace robosync::cli::commands {

using namespace lab;

void add_sweep(CLI::App& app, Result& result, int argc, char** argv) {
  auto o = std::make_shared<SweepOptions>();
  auto compare = std::make_shared<std::string>();
  auto no_plots = std::make_shared<bool>(false);
  auto report = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("sweep", "synchronization against one-way delay, jitter or loss: every point a full run, "
                                          "in the simulation and over real DDS with the same per-link impairment");
  cmd->add_option("swarm", o->swarm, "swarm YAML file every point starts from")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("--param", o->param,
                  "the swept parameter: delay, jitter, loss on network.default and every network.links entry; clock_offset: "
                  "the first robot's clock ahead of the others' (clocks:, sim leg only)")
      ->check(CLI::IsMember({"delay", "jitter", "loss", "clock_offset"}))
      ->capture_default_str();
  cmd->add_option("--values", o->values, "its values (seconds; loss: a probability)")->delimiter(',')->capture_default_str();
  auto* legs = cmd->add_option("--legs", o->legs, "sim (robosync sim), dds (robosync launch, network.apply_to_dds), netem (kernel netem)")
      ->delimiter(',')
      ->check(CLI::IsMember({"sim", "dds", "netem"}))
      ->capture_default_str();
  cmd->add_option("--predictions", o->predictions, "run every point with each agent.peer_prediction")
      ->delimiter(',')
      ->check(CLI::IsMember({"none", "taylor", "reference", "kinematic"}));
  cmd->add_option("--compare", *compare, "predict: every point without and with delay-aware coupling "
                                         "(--predictions none,kinematic)")
      ->check(CLI::IsMember({"predict"}));
  cmd->add_option("--duration", o->duration_s, "run length of each point [s] (default: the file's)")->check(CLI::Range(0.2, 3600.0));
  cmd->add_option("--domain", o->domain, "DDS domain of the real runs (default: the file's)")->check(CLI::Range(0, 232));
  cmd->add_option("--stable-below", o->stable_below, "stable: no divergence, every agent completed, final sync error below this")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--no-plots", *no_plots, "no PNG figure");
  cmd->add_flag("--report", *report, "also write DIR/report.html and DIR/report.md (robosync report)");
  cmd->callback([o, compare, no_plots, report, legs, &result, argc, argv] {
    // A clock error exists in the simulation only (distributed runs use their hosts' clocks).
    if (o->param == "clock_offset" && legs->count() == 0) o->legs = {"sim"};
    if (*compare == "predict") {
      if (!o->predictions.empty()) throw CLI::ValidationError("--compare predict", "sets --predictions none,kinematic: give one of them");
      o->predictions = {"none", "kinematic"};
    }
    o->plots = !*no_plots;
    for (int i = 0; i < argc; ++i) o->command_line += (i ? " " : "") + std::string(argv[i]);
    result.exit_code = run_sweep(*o);
    if (*report) write_report(o->out);
    std::cout << "results: " << std::filesystem::absolute(o->out).string() << " (summary.json, sweep.csv, sweep_" << o->param
              << ".png, <param>_<value>/)\n";
  });
}

}  // namespace robosync::cli::commands
