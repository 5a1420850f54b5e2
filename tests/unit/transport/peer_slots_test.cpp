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

/// Slots that watch silence and deadlines themselves (Watch), as the Fast DDS backend's do: what
/// a reader's liveliness lease and deadline would report, from the samples' arrival times.
TEST(PeerSlotsWatch, APeerSilentForALeaseGoesDownAndEveryDeadlinePeriodWithoutASampleIsAMiss) {
  const std::vector<std::string> peers{"b"};
  PeerSlots<int> sut("a", peers, 0.2, {true, 0.05});
  auto file = [&](std::uint64_t seq) {
    sut.file("b", 1, seq, static_cast<TimeNs>(seq), kInstance, kWriterA, [](StateMessage& m) { m.q = Eigen::VectorXd::Zero(2); });
  };
  auto events = [&] {
    std::vector<PeerEventKind> out;
    PeerEvent e;
    while (sut.pop_event(e)) out.push_back(e.kind);
    return out;
  };
  file(1);
  EXPECT_EQ(events(), std::vector<PeerEventKind>{PeerEventKind::Up});
  std::this_thread::sleep_for(std::chrono::milliseconds(120));  // two deadline periods, within the lease
  EXPECT_TRUE(events().empty()) << "silent for less than a lease: still up";
  EXPECT_EQ(sut.stats(0).deadline_missed, 2U);
  std::this_thread::sleep_for(std::chrono::milliseconds(130));  // 250 ms: past the lease
  EXPECT_EQ(events(), std::vector<PeerEventKind>{PeerEventKind::Down});
  EXPECT_EQ(sut.stats(0).deadline_missed, 5U);
  EXPECT_TRUE(events().empty()) << "down once";
  file(2);  // back: up again, and a new silence counts from here
  EXPECT_EQ(events(), std::vector<PeerEventKind>{PeerEventKind::Up});
  EXPECT_EQ(sut.stats(0).deadline_missed, 5U);
  // The silence took the owner down: a restarted agent's new writer takes the slot at once.
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  (void)events();
  sut.file("b", 2, 1, 1, kInstance, kWriterB, [](StateMessage& m) { m.q = Eigen::VectorXd::Ones(2); });
  EXPECT_EQ(sut.stats(0).duplicate, 0U);
}

TEST(PeerSlotsWatch, WithoutWatchOnlyTheMiddlewareTakesAPeerDown) {
  const std::vector<std::string> peers{"b"};
  PeerSlots<int> sut("a", peers, 0.05);
  sut.file("b", 1, 1, 1, kInstance, kWriterA, [](StateMessage& m) { m.q = Eigen::VectorXd::Zero(2); });
  PeerEvent e;
  ASSERT_TRUE(sut.pop_event(e));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(sut.pop_event(e));
  EXPECT_EQ(sut.stats(0).deadline_missed, 0U);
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
