#pragma once

// `robosync scale`: real swarms of N agents (one process each, all-to-all coupling, started by
// `robosync launch`) at several control rates; per N: discovery time, overruns, peer sample age,
// CPU per agent, lost samples (docs/scale.md).

#include <filesystem>
#include <string>
#include <vector>

namespace robosync::cli {

struct ScaleOptions {
  std::filesystem::path out;
  std::vector<int> agents{2, 4, 8, 16, 32};
  std::vector<int> rates{1000, 100};  ///< control rates, Hz
  double duration_s = 4.0;            ///< run length of each swarm
  std::string middleware = "fastdds";
  std::string transports = "udp";     ///< dds.transports
  int domain = 0;
  bool plots = true;
  std::string command_line;
};

/// Writes DIR/n<N>_<rate>hz/ (the launch run: swarm.yaml, per-robot CSV/JSON/logs, its
/// summary.json), DIR/scale.csv, DIR/summary.json and DIR/scale.png. Returns the exit status.
int run_scale(const ScaleOptions& o);

/// The swarm file of one point: N two-link arms, all-to-all, a sinusoid.
[[nodiscard]] std::string scale_swarm_yaml(const std::string& name, int agents, int rate_hz, double duration_s,
                                           int domain, const std::string& middleware, const std::string& transports);

}  // namespace robosync::cli
