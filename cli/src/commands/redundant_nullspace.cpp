#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>

#include "commands.hpp"
#include "robosync/lab/report.hpp"
#include "robosync/lab/experiments/redundant_nullspace.hpp"

namespace robosync::cli::commands {

using namespace lab;

namespace {

struct Args {
  std::string out;
  std::string arm = "seed";
  double duration = 1.0;
  int substeps = 10;
  std::vector<double> q0;
  bool quiet = false;
  bool no_plots = false;
  bool report = false;
};

/// Progress and results go to stderr, so stdout carries only the results line.
spdlog::logger& progress_log() {
  static const std::shared_ptr<spdlog::logger> logger = spdlog::stderr_color_mt("redundant-nullspace");
  return *logger;
}

void report(const experiments::NullspaceRunSummary& s) {
  progress_log().info("redundant-nullspace: {}: K_s max {:.3f} J, final {:.3f} J; saturated {:.1f} % of steps; max position "
               "error {:.3e} m, final {:.3e} m; q3 crosses zero {} time(s){}",
               s.name, s.ks_max, s.ks_final, 100.0 * s.saturated_fraction, s.max_position_error_m,
               s.final_position_error_m, s.q3_sign_changes_s.size(),
               s.diverged ? fmt::format("; DIVERGED at t = {:.3f} s", s.diverged_at_s) : std::string());
}

int run(const Args& a) {
  experiments::RedundantNullspaceOptions o;
  o.out_dir = a.out;
  o.plots = !a.no_plots;
  o.arm = a.arm;
  o.duration_s = a.duration;
  o.substeps = a.substeps;
  if (!a.q0.empty()) o.q0 = Eigen::Map<const Eigen::VectorXd>(a.q0.data(), static_cast<Eigen::Index>(a.q0.size()));
  if (!a.quiet) {
    o.progress = [](const std::string& sim, double t, double total) {
      progress_log().info("redundant-nullspace: {} {:3.0f} %  t = {:.2f} s of {:.2f} s", sim, 100.0 * t / total, t, total);
    };
  }
  const auto r = experiments::run_redundant_nullspace(o);
  progress_log().info("redundant-nullspace: arm '{}', initial q = [{:.4f}, {:.4f}, {:.4f}] rad", r.arm, r.q0[0], r.q0[1],
               r.q0[2]);
  report(r.sim1);
  report(r.sim2);
  std::cout << "results: " << std::filesystem::absolute(a.out).string()
            << " (summary.json, sim1.csv, sim2.csv, sim{1,2}_{arm,torques,energy_error}.png)\n";
  if (a.report) write_report(a.out);
  return r.sim1.diverged || r.sim2.diverged ? 3 : 0;
}

}  // namespace

void add_redundant_nullspace(CLI::App& app, Result& result) {
  auto a = std::make_shared<Args>();
  auto* cmd = experiment_group(app).add_subcommand(
      "redundant-nullspace", "seed C: optimal torque control of a 3-DOF arm without (sim1) and with (sim2) null-space damping");
  cmd->add_option("--out", a->out, "output directory")->required();
  std::string arms;
  for (const auto& p : experiments::arm_presets()) arms += (arms.empty() ? "" : ", ") + p.name;
  cmd->add_option("--arm", a->arm, "arm parameters: " + arms + " (docs/redundant-arm.md)")->capture_default_str();
  cmd->add_option("--duration", a->duration, "simulated time [s] (the move takes 0.7 s)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--substeps", a->substeps, "RK4 steps per 1 ms control period")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--q0", a->q0, "initial joint angles [rad] (default: most manipulable, q3 < 0)")
      ->expected(3)
      ->delimiter(',');
  cmd->add_flag("-q,--quiet", a->quiet, "no progress output");
  cmd->add_flag("--no-plots", a->no_plots, "do not render the PNGs");
  cmd->add_flag("--report", a->report, "also write DIR/report.html and DIR/report.md (robosync report)");
  cmd->callback([a, &result] { result.exit_code = run(*a); });
}

}  // namespace robosync::cli::commands
