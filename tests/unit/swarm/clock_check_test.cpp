// The coordinator's clock check (clock_check.hpp): the swarm file's tolerance, the refusal that
// names the robot, the news of a clock drifting past the bound and back, and answers that are
// not to this coordinator's probes.

#include <gtest/gtest.h>

#include "robosync/swarm/clock_check.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "loader_refusal.hpp"
#include "support/small_swarm.hpp"

namespace robosync::swarm {
namespace {

using transport::ClockExchange;
using transport::TimeNs;

const std::string kTwo = robosync::test_support::small_swarm("clock-check", robosync::test_support::two_robots());

/// Sends probe `seq` at `t1` through `check` and answers it as robot `id` whose clock is
/// `theta` ahead, over 100 µs each way.
void answer(ClockCheck& check, const std::string& id, std::uint64_t seq, TimeNs t1, TimeNs theta, std::uint64_t incarnation = 1) {
  check.probe_sent(seq, t1);
  ClockExchange e{id, incarnation, seq, t1, t1 + 100'000 + theta, t1 + 120'000 + theta, t1 + 220'000};
  check.add({e}, e.t4);
}

TEST(ClockCheck, ToleranceIsOneControlPeriodUnlessTheFileSaysSo) {
  EXPECT_DOUBLE_EQ(load_swarm_text(kTwo, "two.yaml").clock_tolerance_s(), 0.002);
  EXPECT_DOUBLE_EQ(load_swarm_text(kTwo + "clock: {tolerance: 0.05}\n", "two.yaml").clock_tolerance_s(), 0.05);
  test_support::expect_refused_as(kTwo + "clock: {tolerance: 0}\n", {"zero", "", "", 14, "clock.tolerance", "out of range"});
  test_support::expect_refused_as(kTwo + "clock: {tolarence: 1}\n", {"typo", "", "", 14, "clock.tolarence", "unknown key"});
}

TEST(ClockCheck, RefusesARobotWhoseClockIsBeyondTheToleranceNamingItAndWhatToDo) {
  ClockCheck check(load_swarm_text(kTwo, "two.yaml"));
  EXPECT_EQ(check.untrusted(), (std::vector<std::string>{"arm1", "arm2"}));
  std::uint64_t seq = 100;
  for (int i = 0; i < 4; ++i) {
    answer(check, "arm1", ++seq, 1'000'000'000 + i * 20'000'000, 30'000);       // 30 µs: fine
    answer(check, "arm2", ++seq, 1'000'000'000 + i * 20'000'000, -50'000'000);  // 50 ms behind
  }
  EXPECT_TRUE(check.untrusted().empty());
  const auto refusals = check.refusals();
  ASSERT_EQ(refusals.size(), 1U);
  EXPECT_NE(refusals[0].find("arm2's clock is 50.000 ms behind the coordinator's"), std::string::npos) << refusals[0];
  EXPECT_NE(refusals[0].find("clock.tolerance 2.000 ms"), std::string::npos) << refusals[0];
  EXPECT_NE(refusals[0].find("chrony or ptp4l"), std::string::npos) << refusals[0];
  const auto j = check.robot_json("arm2");
  EXPECT_NEAR(j["offset_us"].get<double>(), -50'000.0, 1.0);
  EXPECT_NEAR(j["rtt_us"].get<double>(), 200.0, 1e-9);
  EXPECT_EQ(j["samples"].get<int>(), 4);
  EXPECT_NEAR(check.swarm_json()["max_clock_offset_us"].get<double>(), 50'000.0, 1.0);
}

TEST(ClockCheck, ReportsAClockDriftingPastTheBoundAndBackOnceEach) {
  ClockCheck check(load_swarm_text(kTwo, "two.yaml"));
  std::uint64_t seq = 0;
  TimeNs t = 1'000'000'000;
  auto round = [&](TimeNs arm1_theta) {
    for (int i = 0; i < 8; ++i, t += 500'000'000) {  // a whole filter window: the new offset wins
      answer(check, "arm1", ++seq, t, arm1_theta);
      answer(check, "arm2", ++seq, t, 0);
    }
  };
  round(0);
  EXPECT_TRUE(check.news(1.0).empty());
  round(5'000'000);
  const auto beyond = check.news(2.0);
  ASSERT_EQ(beyond.size(), 1U);
  EXPECT_NE(beyond[0].find("arm1's clock is 5.000 ms ahead"), std::string::npos) << beyond[0];
  EXPECT_TRUE(check.news(2.5).empty()) << "reported once, not at every probe";
  round(0);
  const auto back = check.news(3.0);
  ASSERT_EQ(back.size(), 1U);
  EXPECT_NE(back[0].find("arm1's clock is back within"), std::string::npos) << back[0];
  EXPECT_NEAR(check.robot_json("arm1")["max_abs_offset_us"].get<double>(), 5000.0, 1.0);
  EXPECT_EQ(check.robot_json("arm1")["beyond_tolerance_reports"].get<int>(), 1);
}

TEST(ClockCheck, DropsAnswersToProbesItDidNotSendAndStartsOverForANewIncarnation) {
  ClockCheck check(load_swarm_text(kTwo, "two.yaml"));
  check.probe_sent(7, 1'000);
  // Another coordinator's probe 7 (its own t1), a robot not in the swarm, a probe never sent.
  check.add({ClockExchange{"arm1", 1, 7, 2'000, 3'000, 3'100, 4'000}, ClockExchange{"arm9", 1, 7, 1'000, 2'000, 2'100, 3'000},
             ClockExchange{"arm1", 1, 8, 1'000, 2'000, 2'100, 3'000}},
            4'000);
  EXPECT_EQ(check.swarm_json()["answers_dropped"].get<int>(), 3);
  EXPECT_EQ(check.robot_json("arm1")["samples"].get<int>(), 0);
  for (std::uint64_t s = 10; s < 14; ++s) answer(check, "arm1", s, static_cast<TimeNs>(s) * 1'000'000, 0, 1);
  EXPECT_EQ(check.robot_json("arm1")["samples"].get<int>(), 4);
  answer(check, "arm1", 20, 20'000'000, 0, 2);  // the agent restarted
  EXPECT_EQ(check.robot_json("arm1")["samples"].get<int>(), 1);
  EXPECT_EQ(check.untrusted(), (std::vector<std::string>{"arm1", "arm2"}));
}

}  // namespace
}  // namespace robosync::swarm
