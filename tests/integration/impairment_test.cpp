// The impairment layer on real processes: `network.apply_to_dds` makes real agents on real
// Fast DDS see the swarm file's per-link delay and loss, as `robosync sim` does. Its own DDS
// domain (190), bounded in time; launch tears its processes down.

#include <gtest/gtest.h>

#include "process_util.hpp"

namespace robosync::testing {
namespace {

TEST(Impairment, ApplyToDdsDelaysAndDropsWhatRealAgentsReceiveAndTheSwarmStaysStable) {
  const auto out = fresh_dir("impairment-dds");
  const auto file = test_swarm(out, "impaired-dds", 190, 4.0);
  // 200 Hz with gains for 200 Hz (the demo's kp 100, kd 20 are for 1 kHz and diverge at 5 ms
  // periods even without delay): the point is the network, and a loaded 2-core machine wakes
  // a faster loop late.
  std::string text = slurp(file);
  text.replace(text.find("control_period: 0.002"), 21, "control_period: 0.005");
  text.replace(text.find("kp: [100, 100]"), 14, "kp: [30, 30]");
  text.replace(text.find("kd: [20, 20]"), 12, "kd: [6, 6]");
  std::ofstream(file) << text;
  // 20 ms one way and 20 % loss on every link; the agents accept peers up to 0.2 s old and the
  // streamed q_d up to 50 ms (it is delayed as well).
  std::ofstream(file, std::ios::app) << "network: {apply_to_dds: true, default: {delay: 0.020, loss: 0.2}}\n"
                                     << "agent: {peer_timeout: 0.2, desired_timeout: 0.05}\n";
  Process launch(ROBOSYNC_BIN, {"launch", file.string(), "--out", (out / "run").string(), "--no-plots"}, out / "launch.log");
  ASSERT_EQ(launch.wait(150), 0) << launch.output();

  const auto s = read_json(out / "run" / "summary.json");
  EXPECT_FALSE(s["diverged"].get<bool>());
  ASSERT_TRUE(s["max_final_sync_error"].is_number()) << "a diverged arm (NaN)";
  EXPECT_LT(s["max_final_sync_error"].get<double>(), 0.02) << launch.output();
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    const auto& r = s["robots"][id];
    EXPECT_TRUE(r["completed"].get<bool>()) << id;
    ASSERT_TRUE(r["max_tracking_error"].is_number()) << id << ": diverged";
    EXPECT_LT(r["max_tracking_error"].get<double>(), 2.0) << id;  // it starts up to 0.9 rad off
    EXPECT_GE(r["peer_age_us"]["p50"].get<double>(), 20'000.0) << id << ": the added delay shows in the peer age";
    const auto& links = r["impairment"]["links"];
    std::uint64_t seen = 0, lost = 0;
    for (const auto& [from, l] : links.items()) {
      EXPECT_EQ(l["overflow"].get<std::uint64_t>(), 0U) << id << " from " << from;
      if (from == "coordinator") continue;
      seen += l["seen"].get<std::uint64_t>();
      lost += l["lost"].get<std::uint64_t>();
    }
    ASSERT_GT(seen, 800U) << id;  // two peers at 200 Hz for 4 s, less what DDS itself skipped
    const double fraction = static_cast<double>(lost) / static_cast<double>(seen);
    EXPECT_GT(fraction, 0.15) << id;
    EXPECT_LT(fraction, 0.25) << id;
    EXPECT_GE(r["samples_lost"].get<std::uint64_t>(), lost) << id;
  }
}

}  // namespace
}  // namespace robosync::testing
