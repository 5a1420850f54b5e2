// robosync: the command-line front end. Subcommands are thin: parse, call the library, report.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <iostream>

#include "robosync/cli/simulation.hpp"
#include "robosync/cli/swarm_spec.hpp"

namespace {

using robosync::cli::SwarmSpec;

int run_validate(const std::string& file) {
  const SwarmSpec s = robosync::cli::load_swarm_file(file);
  const auto graph = robosync::cli::make_coupling_graph(s);
  std::cout << fmt::format("{}: swarm '{}' is valid: {} robots with {} joints, {} coupling ({} directed edges, "
                           "cond(M_c) = {:.3g}), {} trajectory, {} s at {} s period\n",
                           file, s.name, s.robots.size(), s.dof(), s.coupling.topology, graph.edges().size(),
                           graph.condition_number(), s.trajectory.type, s.duration_s, s.control_period_s);
  return 0;
}

int run_sim(const std::string& file, const std::string& out, std::optional<std::uint64_t> seed,
            std::optional<double> duration, bool quiet) {
  SwarmSpec s = robosync::cli::load_swarm_file(file);
  if (seed) s.seed = *seed;
  if (duration) s.duration_s = *duration;
  robosync::cli::SimOptions opt;
  opt.out_dir = out;
  if (!quiet) {
    opt.progress = [](double t, double total, double sync) {
      spdlog::info("sim: {:3.0f} %  t = {:.2f} s of {:.2f} s  swarm sync error {:.3e} rad", 100.0 * t / total, t, total, sync);
    };
  }
  spdlog::info("sim: swarm '{}' from {}: {} robots, {} s at {} s period, seed {}", s.name, file, s.robots.size(),
               s.duration_s, s.control_period_s, s.seed);
  const auto r = robosync::cli::run_simulation(s, opt);
  for (const auto& rr : r.robots) {
    spdlog::info("sim: {:>12}  final sync {:.3e}  final tracking {:.3e}  max sync {:.3e} rad", rr.id, rr.sync.final,
                 rr.tracking.final, rr.sync.max);
  }
  spdlog::info("sim: {} steps in {:.2f} s wall ({:.0f}x real time); max final sync error {:.3e} rad, max final "
               "tracking error {:.3e} rad",
               r.steps, r.wall_s, r.simulated_s / std::max(r.wall_s, 1e-9), r.max_final_sync_error,
               r.max_final_tracking_error);
  std::cout << "results: " << std::filesystem::absolute(out).string() << " (summary.json and one CSV per robot)\n";
  if (r.diverged) {
    spdlog::error("sim: the swarm diverged: {}'s state went non-finite at t = {:.3f} s; the run stopped there",
                  r.diverged_robot, r.diverged_at_s);
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"robosync: distributed synchronization of robot manipulators"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "robosync 0.1.0");

  std::string file;
  auto* validate = app.add_subcommand("validate", "check a swarm file and print what it describes");
  validate->add_option("swarm", file, "swarm YAML file")->required()->check(CLI::ExistingFile);

  std::string out;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration;
  bool quiet = false;
  auto* sim = app.add_subcommand("sim", "run the whole swarm in one process in virtual time");
  sim->add_option("swarm", file, "swarm YAML file")->required()->check(CLI::ExistingFile);
  sim->add_option("--out", out, "output directory for <robot id>.csv and summary.json")->required();
  sim->add_option("--seed", seed, "override the swarm file's seed");
  sim->add_option("--duration", duration, "override the swarm file's duration [s]")->check(CLI::PositiveNumber);
  sim->add_flag("-q,--quiet", quiet, "no progress output");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*validate) return run_validate(file);
    if (*sim) return run_sim(file, out, seed, duration, quiet);
  } catch (const robosync::cli::SwarmFileError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
