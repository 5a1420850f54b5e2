// runtime.desired_period in the in-process simulation: a q_d stream every 10th step, extrapolated
// by the agents in between, synchronizes as the every-step stream does, tracks nearly as well,
// and no agent falls back to its own copy of the trajectory between two samples.
#include <gtest/gtest.h>

#include <string>

#include "robosync/swarm/simulation.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::swarm {
namespace {

const std::string kSwarm = R"(name: desired-stream
control_period: 0.001
duration: 2.0
defaults:
  plant:
    type: planar
    plane: vertical
    links:
      - {length: 0.5, mass: 2.0}
      - {length: 0.4, mass: 1.5}
  controller: {type: pdplus, kp: 100, kd: 20}
robots:
  - id: a
    initial: {q: [0.3, -0.2]}
  - id: b
    initial: {q: [-0.3, 0.2]}
  - id: c
    initial: {q: [0.0, 0.1]}
coupling: {topology: ring, gain: 1.0}
trajectory: {type: sinusoid, amplitude: [0.5, 0.3], frequency: 0.25}
network:
  default: {delay: 0.001}
)";

SimResult simulate(const std::string& extra) {
  SimOptions o;
  o.plots = false;
  return run_simulation(load_swarm_text(kSwarm + extra, "desired.yaml"), o);
}

TEST(DesiredStream, EveryTenthStepSynchronizesAsEveryStepDoes) {
  const SimResult every = simulate("");
  const SimResult tenth = simulate("runtime: {desired_period: 0.01}\n");
  ASSERT_FALSE(every.diverged);
  ASSERT_FALSE(tenth.diverged);
  // The first step runs before the first sample has travelled its 1 ms: one fallback either way.
  for (std::size_t i = 0; i < tenth.robots.size(); ++i) {
    EXPECT_LE(every.robots[i].counters.desired_fallbacks, 1U) << every.robots[i].id;
    EXPECT_EQ(tenth.robots[i].counters.desired_fallbacks, every.robots[i].counters.desired_fallbacks) << tenth.robots[i].id;
    EXPECT_EQ(tenth.robots[i].counters.desired_missing, 0U) << tenth.robots[i].id;
  }
  // Every agent extrapolates the same sample, so their synchronization does not change. Their
  // tracking does a little: q̈_d is held across the period (a jerk x period error in the
  // feedforward), measured 2.4e-5 -> 1.2e-4 rad here (docs/agent.md); a held q_d (no
  // extrapolation) would be off by q̇_d x period, ~8e-3 rad.
  EXPECT_NEAR(tenth.max_final_sync_error, every.max_final_sync_error, 1e-8);
  EXPECT_LT(tenth.max_final_tracking_error, 2.5e-4);
  EXPECT_GT(tenth.max_final_tracking_error, every.max_final_tracking_error) << "the held q̈_d shows";
  // The default timeout for a stream of every 10th step is its period + 10 ms; one given is kept.
  const SimResult given = simulate("runtime: {desired_period: 0.01}\nagent: {desired_timeout: 0.03}\n");
  EXPECT_EQ(given.robots[0].counters.desired_fallbacks, every.robots[0].counters.desired_fallbacks);
}

}  // namespace
}  // namespace robosync::swarm
