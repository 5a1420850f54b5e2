// The readers of robots' streams each backend creates (dds.hpp robot_stream_readers): one decision
// for both vendors, so a mixed swarm has one layout on the wire.
#include <gtest/gtest.h>

#include "robosync/transport/dds.hpp"

namespace robosync::transport {
namespace {

DdsConfig swarm(bool per_robot, bool secured) {
  DdsConfig c;
  c.partition = "s";
  c.robot_partitions = per_robot;
  if (secured) c.security.certificate = "/creds/arm1.pem";  // enabled() is all that is read here
  return c;
}

TEST(RobotStreamReaders, SharedLayoutIsOneReaderInTheSwarmsPartition) {
  const auto r = robot_stream_readers(swarm(false, false), {"arm2", "arm3"});
  ASSERT_EQ(r.size(), 1U);
  EXPECT_EQ(r[0].robot, "");
  EXPECT_TRUE(r[0].partitions.empty()) << "the participant's own subscriber";
  EXPECT_EQ(robot_stream_readers(swarm(false, false), {}).size(), 1U);
}

TEST(RobotStreamReaders, PerRobotPartitionsAreOneReaderOverThePeersPartitionsAndNoneWithoutPeers) {
  const auto r = robot_stream_readers(swarm(true, false), {"arm2", "arm3"});
  ASSERT_EQ(r.size(), 1U);
  EXPECT_EQ(r[0].robot, "");
  EXPECT_EQ(r[0].partitions, (std::vector<std::string>{"s.arm2", "s.arm3"}));
  EXPECT_TRUE(robot_stream_readers(swarm(true, false), {}).empty()) << "an empty list would be the default partition";
}

TEST(RobotStreamReaders, UnderSecurityEveryRobotHasAReaderBoundToItsPartition) {
  const auto r = robot_stream_readers(swarm(true, true), {"arm2", "arm3"});
  ASSERT_EQ(r.size(), 2U);
  EXPECT_EQ(r[0].robot, "arm2");
  EXPECT_EQ(r[0].partitions, std::vector<std::string>{"s.arm2"});
  EXPECT_EQ(r[1].robot, "arm3");
  EXPECT_EQ(r[1].partitions, std::vector<std::string>{"s.arm3"});
}

}  // namespace
}  // namespace robosync::transport
