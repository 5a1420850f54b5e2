// What the control thread asks of the OS (robosync/agent/realtime.hpp).
#include <gtest/gtest.h>

#include <thread>

#include "robosync/agent/realtime.hpp"

namespace {

using robosync::agent::apply_realtime;
using robosync::agent::RealtimeRequest;
using robosync::agent::timer_slack_ns;

// Each case on a thread of its own: the settings are per thread and must not leak into the others.
template <class F>
void on_fresh_thread(F f) {
  std::thread t(f);
  t.join();
}

TEST(Realtime, TheDefaultRequestTightensTheTimerSlackOfTheCallingThreadOnly) {
  const long mine = timer_slack_ns();
  ASSERT_GT(mine, 1) << "a process starts with the default slack (50 us on Linux)";
  on_fresh_thread([] {
    EXPECT_TRUE(apply_realtime(RealtimeRequest{}).empty());
    EXPECT_EQ(timer_slack_ns(), 1);
  });
  EXPECT_EQ(timer_slack_ns(), mine) << "the other threads keep their own slack";
}

TEST(Realtime, ZeroTimerSlackLeavesTheThreadAlone) {
  on_fresh_thread([] {
    const long before = timer_slack_ns();
    RealtimeRequest r;
    r.timer_slack_ns = 0;
    EXPECT_TRUE(apply_realtime(r).empty());
    EXPECT_EQ(timer_slack_ns(), before);
  });
}

TEST(Realtime, SleepUntilNeverWakesEarly) {
  on_fresh_thread([] {
    (void)apply_realtime(RealtimeRequest{});
    for (int i = 0; i < 20; ++i) {
      const auto t = robosync::agent::steady_now() + 200'000;
      robosync::agent::sleep_until(t);
      EXPECT_GE(robosync::agent::steady_now(), t);
    }
  });
}

}  // namespace
