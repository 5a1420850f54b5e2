// runtime.desired_period in the in-process simulation: a q_d stream every 10th step, extrapolated
// by the agents in between, synchronizes as the every-step stream does, tracks nearly as well,
// and no agent falls back to its own copy of the trajectory between two samples.
// runtime.state_period alike: each agent's state every 2nd or 10th step, carried by its peers'
// prediction in between; no peer goes stale, and what it costs in synchronization is bounded.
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

TEST(StateStream, ASlowerStateStreamKeepsEveryPeerCoupled) {
  const SimResult every = simulate("");
  const SimResult half = simulate("runtime: {state_period: 0.002}\n");
  const SimResult tenth = simulate("runtime: {state_period: 0.01}\n");
  for (const SimResult* r : {&every, &half, &tenth}) ASSERT_FALSE(r->diverged);
  for (std::size_t i = 0; i < every.robots.size(); ++i) {
    const auto& e = every.robots[i].counters;
    for (const SimResult* r : {&half, &tenth}) {
      const auto& c = r->robots[i].counters;
      EXPECT_EQ(c.stale_peer_steps, 0U) << r->robots[i].id;
      EXPECT_EQ(c.peers_lost, 0U) << r->robots[i].id;
      EXPECT_EQ(c.steps, e.steps);
    }
    // Each peer's samples: one a step, one in 2, one in 10 (the ring's two peers).
    EXPECT_NEAR(static_cast<double>(half.robots[i].counters.samples_accepted), static_cast<double>(e.samples_accepted) / 2.0, 4.0);
    EXPECT_NEAR(static_cast<double>(tenth.robots[i].counters.samples_accepted), static_cast<double>(e.samples_accepted) / 10.0, 4.0);
  }
  // The peers' prediction (peer_prediction: reference) carries a held sample along q_d and
  // keeps the peer's error from q_d, which changes on the closed loop's time scale (~0.1 s here),
  // not the stream's: synchronization and tracking stay what they are with every step (measured:
  // final sync 2.2952e-5 rad in all three, tracking 2.3916e-5 / 2.3916e-5 / 2.3914e-5 rad).
  for (const SimResult* r : {&half, &tenth}) {
    EXPECT_NEAR(r->max_final_sync_error, every.max_final_sync_error, 1e-3 * every.max_final_sync_error);
    EXPECT_LT(r->max_final_tracking_error, 1.1 * every.max_final_tracking_error);
  }
  // Without prediction the held sample's lag shows: q_ri lags by K q̇_d Δ (measured: final tracking
  // 1.8e-3 rad every step, 1.6e-2 rad every 10th).
  const SimResult none_every = simulate("agent: {peer_prediction: none}\n");
  const SimResult none_tenth = simulate("agent: {peer_prediction: none}\nruntime: {state_period: 0.01}\n");
  EXPECT_GT(none_tenth.max_final_tracking_error, 5 * none_every.max_final_tracking_error);
}

}  // namespace
}  // namespace robosync::swarm
