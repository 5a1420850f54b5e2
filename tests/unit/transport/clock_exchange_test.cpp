// The clock check's arithmetic (clock_exchange.hpp): four stamps give the offset within half the
// round trip whatever the paths' asymmetry, and the filter keeps the least queued exchange.

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "robosync/transport/clock_exchange.hpp"
#include "robosync/transport/transport.hpp"

namespace robosync::transport {
namespace {

/// An exchange over paths of `forward` and `back` ns with the agent's clock `theta` ahead and
/// `hold` ns between the probe's arrival and the answer's departure.
ClockExchange exchange(TimeNs t1, TimeNs theta, TimeNs forward, TimeNs back, TimeNs hold) {
  ClockExchange e;
  e.robot_id = "arm1";
  e.t1 = t1;
  e.t2 = t1 + forward + theta;
  e.t3 = e.t2 + hold;
  e.t4 = e.t3 - theta + back;
  return e;
}

TEST(ClockExchange, SymmetricPathsGiveTheOffsetExactlyAndTheRoundTripLeavesTheAgentsHoldOut) {
  const auto e = exchange(1'000'000'000, 3'200'000, 150'000, 150'000, 40'000);
  EXPECT_EQ(e.offset(), 3'200'000);
  EXPECT_EQ(e.round_trip(), 300'000);
}

TEST(ClockExchange, AnyAsymmetryLeavesTheTruthWithinHalfTheRoundTrip) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<TimeNs> delay(20'000, 5'000'000), hold(0, 2'000'000), theta(-100'000'000'000, 100'000'000'000);
  for (int i = 0; i < 1000; ++i) {
    const TimeNs truth = theta(rng);
    const auto e = exchange(1'700'000'000'000'000'000, truth, delay(rng), delay(rng), hold(rng));
    EXPECT_LE(std::abs(e.offset() - truth), e.round_trip() / 2 + 1) << i;
  }
}

TEST(ClockFilter, KeepsTheExchangeWithTheSmallestRoundTripAndIsTrustedAfterAFew) {
  ClockFilter f(8);
  const TimeNs truth = -42'000'000;  // the agent 42 ms behind
  // Queued exchanges (one path slow) and one that went straight through.
  const TimeNs forward[] = {900'000, 2'000'000, 120'000, 3'000'000};
  const TimeNs back[] = {100'000, 150'000, 110'000, 100'000};
  for (int i = 0; i < 4; ++i) {
    EXPECT_FALSE(f.trusted());
    ASSERT_TRUE(f.add(exchange(1'000'000'000 + i * 20'000'000, truth, forward[i], back[i], 10'000)));
  }
  EXPECT_TRUE(f.trusted());
  EXPECT_EQ(f.samples(), 4U);
  EXPECT_EQ(f.round_trip(), 230'000);
  EXPECT_EQ(f.offset(), truth + (120'000 - 110'000) / 2);
}

TEST(ClockFilter, ForgetsExchangesOlderThanItsWindow) {
  ClockFilter f(2);
  ASSERT_TRUE(f.add(exchange(0, 5'000'000, 10'000, 10'000, 0)));         // the best, then gone
  ASSERT_TRUE(f.add(exchange(100'000'000, 7'000'000, 200'000, 200'000, 0)));
  ASSERT_TRUE(f.add(exchange(200'000'000, 7'000'000, 300'000, 300'000, 0)));
  EXPECT_EQ(f.offset(), 7'000'000) << "a clock that moved is followed within the window";
}

TEST(ClockFilter, RefusesExchangesThatCannotBe) {
  ClockFilter f;
  auto e = exchange(1'000'000, 0, 100'000, 100'000, 0);
  e.t4 = e.t1 - 1;  // an answer before its probe: another coordinator's t1, or a stepped clock
  EXPECT_FALSE(f.add(e));
  EXPECT_EQ(f.rejected(), 1U);
  EXPECT_EQ(f.samples(), 0U);
}

TEST(ClockFilter, ExcessIsWhatIsBeyondTheToleranceForCertain) {
  ClockFilter f;
  ASSERT_TRUE(f.add(exchange(0, 2'000'000, 500'000, 500'000, 0)));  // θ = 2 ms ± 0.5 ms
  EXPECT_EQ(f.excess(1'000'000), 500'000);
  EXPECT_EQ(f.excess(1'500'000), 0) << "1.5 ms is within the error bound: not provably beyond";
  EXPECT_LT(f.excess(2'000'000), 0);
}

TEST(ClockExchangeInbox, StampsTheArrivalWithItsClockAndHandsEachExchangeOverOnce) {
  ClockExchangeInbox inbox;
  inbox.file("arm1", 7, 1, 100, 200, 210);  // before use_clock(): no t4 to give it
  ManualClock clock;
  inbox.use_clock(clock);
  clock.set(400);
  inbox.file("arm1", 7, 2, 300, 350, 360);
  std::vector<ClockExchange> out;
  inbox.take(out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].robot_id, "arm1");
  EXPECT_EQ(out[0].seq, 2U);
  EXPECT_EQ(out[0].t4, 400);
  EXPECT_EQ(out[0].round_trip(), 90);
  inbox.take(out);
  EXPECT_EQ(out.size(), 1U) << "taken once";
}

}  // namespace
}  // namespace robosync::transport
