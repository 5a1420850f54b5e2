// The receive-side refusals every DDS backend shares (peer_slots.hpp), with plain ints for the
// vendor's instance and publication handles.
#include <gtest/gtest.h>

#include <thread>

#include "robosync/transport/peer_slots.hpp"

namespace robosync::transport {
namespace {

constexpr int kInstance = 1;  // one key (robot id) is one instance, whoever writes it
constexpr int kWriterA = 10;
constexpr int kWriterB = 20;

class PeerSlotsTest : public ::testing::Test {
 protected:
  void file(int writer, std::uint64_t incarnation, std::uint64_t seq, double q) {
    sut_.file("b", incarnation, seq, static_cast<TimeNs>(seq), kInstance, writer,
              [&](StateMessage& m) { m.q = Eigen::VectorXd::Constant(2, q); });
  }
  double latest_q() {
    StateMessage m;
    EXPECT_TRUE(sut_.latest(0, m));
    return m.q[0];
  }

  std::vector<std::string> peers_{"b"};
  PeerSlots<int> sut_{"a", peers_, 0.2};
};

TEST_F(PeerSlotsTest, ASecondWriterClaimingALivePeersIdIsDroppedAndCountedNotMixedIn) {
  file(kWriterA, 1, 1, 0.1);
  file(kWriterB, 2, 1, 9.0);  // an impostor (or a misconfigured twin) with the same robot id
  file(kWriterA, 1, 2, 0.2);
  file(kWriterB, 2, 2, 9.0);

  EXPECT_EQ(latest_q(), 0.2);
  EXPECT_EQ(sut_.stats(0).duplicate, 2U);
  EXPECT_EQ(sut_.stats(0).received, 4U);
}

TEST_F(PeerSlotsTest, ARestartedAgentTakesOverOnceTheOldWriterIsDown) {
  file(kWriterA, 1, 7, 0.1);
  sut_.down(kWriterA);  // liveliness lost: the old process is gone
  file(kWriterB, 2, 1, 0.3);

  EXPECT_EQ(latest_q(), 0.3);
  EXPECT_EQ(sut_.stats(0).duplicate, 0U);
}

TEST_F(PeerSlotsTest, ARestartedAgentTakesOverWhenTheOldWriterWasSilentForALease) {
  file(kWriterA, 1, 7, 0.1);
  std::this_thread::sleep_for(std::chrono::milliseconds(250));  // > the 0.2 s lease
  file(kWriterB, 2, 1, 0.3);

  EXPECT_EQ(latest_q(), 0.3);
  EXPECT_EQ(sut_.stats(0).duplicate, 0U);
}

TEST_F(PeerSlotsTest, TheLossOfAReplacedWriterDoesNotTakeTheLiveOwnerDown) {
  file(kWriterA, 1, 1, 0.1);
  sut_.down(kWriterA);
  file(kWriterB, 2, 1, 0.3);
  PeerEvent ev;
  while (sut_.pop_event(ev)) {
  }

  sut_.down(kWriterA);  // a late notification about the old writer

  EXPECT_FALSE(sut_.pop_event(ev));
}

TEST_F(PeerSlotsTest, ASequenceNumberThatDoesNotAdvanceIsDroppedBeforeItOverwritesANewerSample) {
  file(kWriterA, 1, 5, 0.5);
  file(kWriterA, 1, 3, 0.3);  // reordered or replayed
  file(kWriterA, 1, 5, 0.9);  // repeated

  EXPECT_EQ(latest_q(), 0.5);
  EXPECT_EQ(sut_.stats(0).backwards, 2U);
  file(kWriterA, 1, 6, 0.6);
  EXPECT_EQ(latest_q(), 0.6);
}

TEST_F(PeerSlotsTest, ANewIncarnationOfTheSameWriterStartsItsCountOver) {
  file(kWriterA, 1, 5, 0.5);
  file(kWriterA, 2, 1, 0.1);

  EXPECT_EQ(latest_q(), 0.1);
  EXPECT_EQ(sut_.stats(0).backwards, 0U);
}

TEST(CoordinatorInbox, AReaderBoundToARobotsPartitionTakesOnlyThatRobotsSamplesAndCountsTheRest) {
  CoordinatorInbox inbox;
  EXPECT_TRUE(inbox.admits("arm1", "arm1"));
  EXPECT_FALSE(inbox.admits("arm1", "arm2"));  // arm1 speaking for arm2
  EXPECT_FALSE(inbox.admits("arm1", ""));
  EXPECT_EQ(inbox.impersonating.load(), 2U);
}

TEST(CoordinatorInbox, AReaderOfEveryPartitionChecksNoBinding) {
  CoordinatorInbox inbox;  // no per-robot partitions: no partition says who sent a sample
  EXPECT_TRUE(inbox.admits("", "arm1"));
  EXPECT_TRUE(inbox.admits("", "arm2"));
  EXPECT_EQ(inbox.impersonating.load(), 0U);
}

}  // namespace
}  // namespace robosync::transport
