// robosync scale: real swarms of N agent processes at several rates (docs/scale.md).
#include <unistd.h>

#include <iostream>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "robosync/lab/report.hpp"
#include "robosync/lab/scale.hpp"

namespace robosync::cli::commands {

using namespace lab;

void add_scale(CLI::App& app, Result& result, int argc, char** argv) {
  auto o = std::make_shared<ScaleOptions>();
  auto domain = std::make_shared<std::optional<int>>();
  auto no_plots = std::make_shared<bool>(false);
  auto report = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("scale", "swarms of N agent processes (all-to-all, ring or star) at 1 kHz and 100 Hz: overruns, "
                                          "discovery, peer age, CPU, wake-ups, losses against N");
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("--n", o->agents, "swarm sizes")->delimiter(',')->capture_default_str();
  cmd->add_option("--rates", o->rates, "control rates [Hz]")->delimiter(',')->capture_default_str();
  cmd->add_option("--duration", o->duration_s, "run length of each swarm [s]")->check(CLI::Range(0.2, 600.0))->capture_default_str();
  cmd->add_option("--middleware", o->middleware, "DDS implementation of every process")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}))
      ->capture_default_str();
  cmd->add_option("--transports", o->transports, "dds.transports (Fast DDS)")
      ->check(CLI::IsMember({"udp", "shm"}))
      ->capture_default_str();
  cmd->add_option("--topology", o->topology, "the coupling graph of every swarm (a star's center is its first robot)")
      ->check(CLI::IsMember({"all-to-all", "ring", "star"}))
      ->capture_default_str();
  cmd->add_option("--fifo-priority", o->fifo_priority,
                  "SCHED_FIFO priority of every agent's control thread (realtime.fifo_priority; 0: normal scheduling)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  cmd->add_option("--variants", o->variants,
                  "configurations to run side by side at every point, the first is the baseline: "
                  "<fastdds|cyclonedds>[+udp|+shm][+fifo|+fifo=P][+shared|+per_robot][+desired=HZ][+state=HZ], e.g. "
                  "fastdds,fastdds+fifo,cyclonedds+fifo,cyclonedds+fifo+shared (dds.state_layout; per_robot by default), "
                  "cyclonedds+fifo+desired=100 (the coordinator's q_d stream at 100 Hz: runtime.desired_period), "
                  "cyclonedds+fifo+state=500 (each agent's state at 500 Hz: runtime.state_period), or "
                  "udp[+thread][+fifo][+desired=HZ][+state=HZ] (the same traffic over plain UDP, no DDS: the floor) "
                  "(default: one, from --middleware, --transports, --fifo-priority)")
      ->delimiter(',');
  cmd->add_option("--repeats", o->repeats,
                  "runs of every point (variants interleaved); N holds when the median overrun share is < 1 %")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--domain", *domain, "DDS domain (default: 110 + pid % 60; every swarm has its own partition)")
      ->check(CLI::Range(0, 232));
  cmd->add_flag("--no-plots", *no_plots, "no PNG figure");
  cmd->add_flag("--report", *report, "also write DIR/report.html and DIR/report.md (robosync report)");
  cmd->callback([o, cmd, domain, no_plots, report, &result, argc, argv] {
    o->domain = domain->value_or(110 + static_cast<int>(::getpid() % 60));
    o->plots = !*no_plots;
    if (!o->variants.empty()) {
      for (const char* opt : {"--middleware", "--transports"}) {
        if (cmd->count(opt) > 0) spdlog::warn("scale: {} is ignored: --variants names each configuration's own", opt);
      }
    }
    for (int i = 0; i < argc; ++i) o->command_line += (i ? " " : "") + std::string(argv[i]);
    result.exit_code = run_scale(*o);
    if (*report) write_report(o->out);
    std::cout << "results: " << std::filesystem::absolute(o->out).string() << " (summary.json, scale.csv, scale.png, n<N>_<rate>hz[_<variant>]/)\n";
  });
}

}  // namespace robosync::cli::commands
