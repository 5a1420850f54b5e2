#pragma once

// `robosync latency`: round-trip and one-way latency of one joint-state payload over the plain
// UDP floor, the raw vendor DDS paths and robosync's own transport path, side by side in one run
// (docs/latency.md). The partner of every ping-pong is a separate process: this same binary's
// hidden `latency-echo` subcommand.

#include <filesystem>
#include <string>
#include <vector>

namespace robosync::lab {

struct LatencyOptions {
  std::filesystem::path out;
  std::vector<std::string> paths;   ///< empty: every path (latency::path_names())
  std::vector<int> joints{2, 6, 16};
  std::vector<int> rates{100, 1000, 0};  ///< Hz; 0: as fast as possible (next ping on the pong)
  int samples = 2000;   ///< round trips per segment at 1 kHz and flat out; 100 Hz gets a fifth
  int warmup = 50;      ///< round trips dropped at the start of every segment
  int domain = 0;
  std::string partition;
  bool plots = true;
  std::string command_line;
};

/// Runs every path x joints x rate and writes DIR/latency.csv, DIR/rtt_samples.csv,
/// DIR/summary.json and the PNG figures. Progress goes to stderr. Returns the exit status.
int run_latency(const LatencyOptions& o);

/// The partner process: echoes every ping on `path` until SIGTERM, then writes the one-way ages
/// it saw (per segment) to `result` as JSON.
int run_latency_echo(const std::string& path, int domain, const std::string& partition, int udp_port,
                     const std::filesystem::path& result, int warmup);

}  // namespace robosync::lab
