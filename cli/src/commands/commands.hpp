#pragma once

// Each robosync subcommand lives in its own file and registers itself here, so adding a command
// (an experiment, launch, compose, ...) touches main.cpp in one line.

#include <CLI/CLI.hpp>

namespace robosync::cli::commands {

/// Where a command leaves its exit status (0 ok, 1 failure, 2 refused input, 3 diverged run).
struct Result {
  int exit_code = 0;
};

void add_validate(CLI::App& app, Result& result);
void add_sim(CLI::App& app, Result& result);
void add_launch(CLI::App& app, Result& result);
/// `robosync experiment <name>`: paper reproductions and studies; returns the group so each
/// experiment can add itself.
CLI::App& experiment_group(CLI::App& app);
/// `robosync experiment redundant-nullspace` (seed C).
void add_redundant_nullspace(CLI::App& app, Result& result);
/// `robosync experiment scara-deadband` (seed B, docs/scara-sliding-mode.md).
void add_experiment_scara_deadband(CLI::App& app, Result& result);
/// `robosync latency` (docs/latency.md) and its hidden partner `latency-echo`; argv is recorded.
void add_latency(CLI::App& app, Result& result, int argc, char** argv);
/// `robosync scale` (docs/scale.md).
void add_scale(CLI::App& app, Result& result, int argc, char** argv);
/// `robosync sweep` (docs/impairment.md).
void add_sweep(CLI::App& app, Result& result, int argc, char** argv);
/// `robosync report DIR` (docs/report.md).
void add_report(CLI::App& app, Result& result);
/// `robosync compose SWARM --out DIR [--run]` (docs/docker.md).
void add_compose(CLI::App& app, Result& result);
/// `robosync summarize DIR [DIR2 ...]`: summary.json of a run whose processes something else
/// started, merged from one folder per host when given several.
void add_summarize(CLI::App& app, Result& result);
/// `robosync security init` (docs/security.md).
void add_security(CLI::App& app, Result& result);
/// `robosync replay REC --out DIR [--check] [--swarm OTHER]` (docs/record.md).
void add_replay(CLI::App& app, Result& result);
/// `robosync urdf SWARM --robot ID` (docs/ros2.md).
void add_urdf(CLI::App& app, Result& result);

}  // namespace robosync::cli::commands
