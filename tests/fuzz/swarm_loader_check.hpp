#pragma once

// The property the swarm-loader fuzzer checks, shared with its regression test
// (tests/unit/cli/fuzz_regression_test.cpp), which replays tests/fuzz/regressions/swarm_loader/.

#include <cstdio>
#include <cstdlib>
#include <string>

#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::fuzz {

[[noreturn]] inline void broken(const char* what) {
  std::fprintf(stderr, "fuzz property broken: %s\n", what);
  std::abort();
}

/// Loads `text`; aborts (a fuzzer finding) when anything but a SwarmFileError escapes or an
/// accepted file cannot be used. Returns whether it was accepted.
inline bool check_swarm_text(const std::string& text) {
  swarm::SwarmSpec spec;
  try {
    spec = swarm::load_swarm_text(text, "fuzz.yaml");
  } catch (const swarm::SwarmFileError& e) {
    if (e.line() < 0 || e.reason().empty()) broken("a refusal without a line or a reason");
    return false;
  }
  // Accepted: everything a run builds from it must build.
  (void)swarm::make_coupling_graph(spec);
  for (const auto& r : spec.robots) {
    (void)swarm::make_plant(r.plant);
    (void)swarm::make_tracker(r, spec.coupling.space);
  }
  (void)swarm::make_trajectory(spec.trajectory, spec.dim());
  try {
    (void)swarm::parse_trajectory_yaml(swarm::trajectory_to_yaml(spec.trajectory), spec.coupling.space, spec.dim(), "round trip");
  } catch (const swarm::SwarmFileError&) {
    broken("an accepted trajectory does not survive its YAML round trip");
  }
  return true;
}

}  // namespace robosync::fuzz
