#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "robosync/lab/report.hpp"
#include "robosync/swarm/simulation.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::cli::commands {

using namespace swarm;
using namespace lab;

namespace {

struct SimArgs {
  std::string file;
  std::string out;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration;
  bool quiet = false;
  bool no_plots = false;
  bool report = false;
};

int run(const SimArgs& a) {
  SwarmSpec s = load_swarm_file(a.file);
  if (a.seed) s.seed = *a.seed;
  if (a.duration) s.duration_s = *a.duration;
  SimOptions opt;
  opt.out_dir = a.out;
  opt.plots = !a.no_plots;
  opt.coupling_checked = true;  // by load_swarm_file; --seed and --duration leave the coupling alone
  if (!a.quiet) {
    opt.progress = [units = s.units()](double t, double total, double sync) {
      spdlog::info("sim: {:3.0f} %  t = {:.2f} s of {:.2f} s  swarm sync error {:.3e} {}", 100.0 * t / total, t, total,
                   sync, units);
    };
  }
  spdlog::info("sim: swarm '{}' from {}: {} robots, {} s at {} s period, seed {}", s.name, a.file, s.robots.size(),
               s.duration_s, s.control_period_s, s.seed);
  const auto r = run_simulation(s, opt);
  for (const auto& rr : r.robots) {
    spdlog::info("sim: {:>12}  final sync {:.3e}  final tracking {:.3e}  max sync {:.3e} {}", rr.id, rr.sync.final,
                 rr.tracking.final, rr.sync.max, s.units());
  }
  spdlog::info("sim: {} steps in {:.2f} s wall ({:.3g}x real time), peak memory {:.0f} MiB, {} coupling edges; max final "
               "sync error {:.3e} {}, max final tracking error {:.3e} {}",
               r.steps, r.wall_s, r.simulated_s / std::max(r.wall_s, 1e-9), r.peak_rss_mib, r.coupling_edges,
               r.max_final_sync_error, s.units(), r.max_final_tracking_error, s.units());
  std::cout << "results: " << std::filesystem::absolute(a.out).string()
            << (a.no_plots ? " (summary.json and one CSV per robot)\n" : " (summary.json, errors.png and one CSV per robot)\n");
  if (r.diverged) {
    spdlog::error("sim: the swarm diverged: {}'s state went non-finite at t = {:.3f} s; the run stopped there",
                  r.diverged_robot, r.diverged_at_s);
    return 3;
  }
  if (a.report) write_report(a.out);
  return 0;
}

}  // namespace

void add_sim(CLI::App& app, Result& result) {
  auto a = std::make_shared<SimArgs>();
  auto* cmd = app.add_subcommand("sim", "run the whole swarm in one process in virtual time");
  cmd->add_option("swarm", a->file, "swarm YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "output directory for <robot id>.csv and summary.json")->required();
  cmd->add_option("--seed", a->seed, "override the swarm file's seed");
  cmd->add_option("--duration", a->duration, "override the swarm file's duration [s]")->check(CLI::PositiveNumber);
  cmd->add_flag("-q,--quiet", a->quiet, "no progress output");
  cmd->add_flag("--no-plots", a->no_plots, "do not render DIR/errors.png");
  cmd->add_flag("--report", a->report, "also write DIR/report.html and DIR/report.md (robosync report)");
  cmd->callback([a, &result] { result.exit_code = run(*a); });
}

}  // namespace robosync::cli::commands
