// robosync summarize: the summary of a distributed run whose processes something else started
// (containers, agents by hand, a launch per host), from one folder or merged from several.
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include "commands.hpp"
#include "robosync/lab/report.hpp"
#include "robosync/swarm/run_summary.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::cli::commands {

namespace fs = std::filesystem;

void add_summarize(CLI::App& app, Result& result) {
  struct Args {
    std::vector<std::string> dirs;
    std::string out;
    std::string swarm;
    std::string mode = "compose";
    bool no_plots = false;
    bool report = false;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("summarize",
                                 "merge the files a distributed run left in DIR (containers, agents started by hand), or in "
                                 "the folders of several hosts (a launch per host), into summary.json and errors.png, as "
                                 "robosync launch does");
  cmd->add_option("dir", a->dirs, "the run's folder, or one folder per host (<id>.csv, <id>.json, coordinator.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", a->out, "where the merged run goes (default: the first folder)");
  cmd->add_option("--swarm", a->swarm, "the swarm file the processes ran (default: the first folder's swarm.yaml)");
  cmd->add_option("--mode", a->mode, "summary.json's \"mode\"")->capture_default_str();
  cmd->add_flag("--no-plots", a->no_plots, "do not render errors.png");
  cmd->add_flag("--report", a->report, "also write report.html and report.md (robosync report)");
  cmd->callback([a, &result] {
    std::vector<fs::path> dirs;
    for (const auto& d : a->dirs) dirs.push_back(fs::absolute(d));
    const fs::path out = a->out.empty() ? dirs.front() : fs::absolute(a->out);
    const fs::path swarm_file = a->swarm.empty() ? dirs.front() / "swarm.yaml" : fs::path(a->swarm);
    if (!fs::exists(swarm_file)) {
      throw std::invalid_argument("summarize: " + swarm_file.string() + " does not exist: give the swarm file with --swarm");
    }
    const swarm::SwarmSpec spec = swarm::load_swarm_file(swarm_file.string());
    if (dirs.size() > 1 || out != dirs.front()) {
      for (const auto& line : swarm::merge_run_folders(spec, dirs, out)) std::cout << "merged: " << line << "\n";
    }
    swarm::RunSummaryOptions options;
    options.mode = a->mode;
    options.plots = !a->no_plots;
    swarm::log_run_summary(spec, swarm::write_run_summary(spec, out, options), "summarize");
    if (a->report) lab::write_report(out);
    std::cout << "summary: " << (out / "summary.json").string() << "\n";
    result.exit_code = 0;
  });
}

}  // namespace robosync::cli::commands
