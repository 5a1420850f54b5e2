// What the control thread asks of the OS (robosync/agent/realtime.hpp).
#include <gtest/gtest.h>

#include <thread>

#include <time.h>

#include <algorithm>
#include <cmath>

#include "robosync/agent/realtime.hpp"
#include "robosync/agent/swarm_clock.hpp"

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

using robosync::agent::SwarmClock;
using robosync::transport::TimeNs;

TimeNs wall_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

TEST(SwarmClock, ReadsTheWallClockPlusTheInjectedOffset) {
  const SwarmClock sut(2'000'000'000);
  const TimeNs before = wall_ns();
  const TimeNs t = sut.now();
  const TimeNs after = wall_ns();
  // A millisecond of slack: the offset was read at construction, a few µs ago.
  EXPECT_GE(t, before + 2'000'000'000 - 1'000'000);
  EXPECT_LE(t, after + 2'000'000'000 + 1'000'000);
  EXPECT_EQ(sut.to_monotonic(sut.from_monotonic(12345)), 12345);
}

/// How far this host's own wall clock moved against CLOCK_MONOTONIC since `base` (a
/// wall_minus_mono() reading). A VM's CLOCK_REALTIME is adjusted under it (seen here: 36 µs in
/// 20 s, and once a 0.5 ms step in the middle of these tests, which failed them): the swarm
/// clock rightly follows that too, so the checks below expect it on top of the injected step.
TimeNs wall_minus_mono() { return wall_ns() - robosync::agent::steady_now(); }

TEST(SwarmClock, AWallClockStepIsSlewedAtMostFiveHundredPpmAndTimeNeverRunsBackwards) {
  // Arrange: the wall clock "steps" back by 1 s (a test injection is exactly a wall clock that is off).
  SwarmClock sut;
  const TimeNs offset0 = sut.offset();
  const TimeNs host0 = wall_minus_mono();
  sut.set_injected_offset(-1'000'000'000);
  TimeNs last = sut.now();
  TimeNs moved = 0;

  // Act: resync every 10 ms for 0.2 s, as the agent does every status period.
  for (int i = 0; i < 20; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const TimeNs left = sut.resync();
    const TimeNs host = wall_minus_mono() - host0;
    const TimeNs t = sut.now();
    // Assert: swarm time keeps running forward, and what is left is the step less the slew so far
    // (plus whatever the host's own wall clock did meanwhile).
    EXPECT_GT(t, last) << i;
    last = t;
    moved = offset0 - sut.offset();
    EXPECT_NEAR(static_cast<double>(left), -1e9 + static_cast<double>(moved) + static_cast<double>(host), 2e5) << i;
  }
  // 0.2 s at 500 ppm: 100 µs of the 1 s step (a sleep may run long, so up to 200 µs; never more
  // than the bound allows for the time that passed, never the step at once).
  EXPECT_GT(moved, 90'000);
  EXPECT_LT(moved, 400'000);
}

TEST(SwarmClock, AStepWithinTheSlewOfTheTimeSinceTheLastResyncIsTakenWhole) {
  SwarmClock sut;
  const TimeNs host0 = wall_minus_mono();
  const TimeNs t0 = robosync::agent::steady_now();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // 500 ppm of 0.1 s = 50 µs
  sut.set_injected_offset(20'000);                                // a 20 µs step
  const TimeNs host = wall_minus_mono() - host0;
  // Taken whole: nothing left to slew, unless the host's own wall clock moved by more than the
  // slew allows minus the 20 µs (then that much is left, and no more).
  const double allowed = 500e-6 * static_cast<double>(robosync::agent::steady_now() - t0);
  const double excess = std::max(0.0, std::abs(20'000.0 + static_cast<double>(host)) - allowed);
  EXPECT_NEAR(std::abs(static_cast<double>(sut.resync())), excess, 5e3) << "host clock moved " << host << " ns";
}

}  // namespace
