// robosync latency: transport latency side by side (docs/latency.md); and its hidden partner,
// robosync latency-echo, which the command starts once per path.
#include <unistd.h>

#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "robosync/lab/latency.hpp"

namespace robosync::cli::commands {

using namespace lab;

namespace {

struct EchoArgs {
  std::string path;
  int domain = 0;
  std::string partition;
  int udp_port = 0;
  int warmup = 0;
  std::string result;
};

std::string joined(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
  return s;
}

}  // namespace

void add_latency(CLI::App& app, Result& result, int argc, char** argv) {
  auto o = std::make_shared<LatencyOptions>();
  auto domain = std::make_shared<std::optional<int>>();
  auto quick = std::make_shared<bool>(false);
  auto no_plots = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand(
      "latency", "round-trip latency of a joint state: UDP floor, raw Fast DDS / Cyclone DDS, robosync's path, side by side");
  cmd->add_option("--out", o->out, "output directory (latency.csv, rtt_samples.csv, summary.json, PNG figures)")->required();
  cmd->add_option("--paths", o->paths, "paths to measure (default all: udp, fastdds-udp, fastdds-udp-thread, fastdds-shm, "
                                       "cyclonedds, cyclonedds-thread, robosync-fastdds, robosync-cyclonedds)")
      ->delimiter(',');
  cmd->add_option("--joints", o->joints, "joint counts of the payload")->delimiter(',')->capture_default_str();
  cmd->add_option("--rates", o->rates, "ping rates in Hz, 0 = as fast as possible")->delimiter(',')->capture_default_str();
  cmd->add_option("--samples", o->samples, "round trips per segment (100 Hz: a fifth)")
      ->check(CLI::Range(10, 1000000))
      ->capture_default_str();
  cmd->add_option("--warmup", o->warmup, "round trips dropped at the start of each segment")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--domain", *domain, "DDS domain (default: 110 + pid % 60; each path has its own partition)")
      ->check(CLI::Range(0, 232));
  cmd->add_flag("--quick", *quick, "a short run: 200 round trips per segment, 20 warm-up");
  cmd->add_flag("--no-plots", *no_plots, "no PNG figures");
  cmd->callback([o, domain, quick, no_plots, &result, argc, argv] {
    o->domain = domain->value_or(110 + static_cast<int>(::getpid() % 60));
    o->partition = "latency-" + std::to_string(::getpid());
    if (*quick) {
      o->samples = 200;
      o->warmup = 20;
    }
    o->plots = !*no_plots;
    o->command_line = joined(argc, argv);
    result.exit_code = run_latency(*o);
    std::cout << "results: " << std::filesystem::absolute(o->out).string()
              << " (summary.json, latency.csv, rtt_samples.csv, cdf_*.png, hist_*.png, rtt_vs_joints.png)\n";
  });

  auto e = std::make_shared<EchoArgs>();
  auto* echo = app.add_subcommand("latency-echo", "the partner process of `robosync latency`");
  echo->group("");  // hidden: started by `robosync latency` only
  echo->add_option("--path", e->path)->required();
  echo->add_option("--domain", e->domain)->required();
  echo->add_option("--partition", e->partition)->required();
  echo->add_option("--udp-port", e->udp_port);
  echo->add_option("--warmup", e->warmup);
  echo->add_option("--result", e->result)->required();
  echo->callback([e, &result] {
    result.exit_code = run_latency_echo(e->path, e->domain, e->partition, e->udp_port, e->result, e->warmup);
  });
}

}  // namespace robosync::cli::commands
