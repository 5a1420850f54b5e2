// One swarm file for every host (docs/hosts.md): robots[i].host and coordinator.host, all or
// none; with them the traffic leaves loopback and discovery is unicast to the hosts unless the
// file says otherwise.

#include <gtest/gtest.h>

#include "loader_refusal.hpp"
#include "support/small_swarm.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::swarm {
namespace {

const std::string kOnHosts =
    robosync::test_support::small_swarm("on-hosts", robosync::test_support::two_robots("10.0.0.1", "10.0.0.2") +
                                              "  - id: arm3\n    host: 10.0.0.2\n    initial: {q: [0.0, 0.05]}\n") +
    "coordinator: {host: 10.0.0.1}\n";

using robosync::swarm::test_support::edited;

TEST(HostsConfig, RobotsOnHostsLeaveLoopbackAndDiscoverEachHostByUnicast) {
  const SwarmSpec s = load_swarm_text(kOnHosts, "hosts.yaml");
  EXPECT_TRUE(s.on_hosts());
  EXPECT_EQ(s.robots[1].host, "10.0.0.2");
  EXPECT_EQ(s.coordinator_host, "10.0.0.1");
  EXPECT_FALSE(s.dds.loopback_only);
  EXPECT_EQ(s.dds.discovery.mode, transport::DiscoveryMode::Peers);
  EXPECT_EQ(s.dds.discovery.peers, (std::vector<std::string>{"10.0.0.1", "10.0.0.2"})) << "each host once";
}

TEST(HostsConfig, WithoutHostsNothingChanges) {
  const SwarmSpec s = load_swarm_text(
      edited(edited(edited(edited(kOnHosts, "    host: 10.0.0.1\n", ""), "    host: 10.0.0.2\n", ""), "    host: 10.0.0.2\n", ""),
             "coordinator: {host: 10.0.0.1}\n", ""),
      "hosts.yaml");
  EXPECT_FALSE(s.on_hosts());
  EXPECT_TRUE(s.dds.loopback_only);
  EXPECT_EQ(s.dds.discovery.mode, transport::DiscoveryMode::Multicast);
}

TEST(HostsConfig, TheFilesOwnDiscoveryIsKeptAndAServerWithoutAnAddressIsTheCoordinatorsHost) {
  const SwarmSpec peers = load_swarm_text(kOnHosts + "dds: {discovery: {mode: peers, peers: [robots.lan]}}\n", "hosts.yaml");
  EXPECT_EQ(peers.dds.discovery.peers, (std::vector<std::string>{"robots.lan"}));
  const SwarmSpec server = load_swarm_text(kOnHosts + "dds: {discovery: {mode: server}}\n", "hosts.yaml");
  ASSERT_EQ(server.dds.discovery.servers.size(), 1U);
  EXPECT_EQ(server.dds.discovery.servers[0].address, "10.0.0.1");
  EXPECT_FALSE(server.dds.loopback_only);
}

TEST(HostsConfig, AllOrNoneAndNotOnLoopbackAreRefusedWithTheKeyAndLine) {
  using test_support::expect_refused_as;
  expect_refused_as(edited(kOnHosts, "    host: 10.0.0.1\n", ""),
                    {"robot without", "", "", 8, "robots[0].host", "missing, while robots[1] names its host"});
  expect_refused_as(edited(kOnHosts, "coordinator: {host: 10.0.0.1}\n", ""),
                    {"no coordinator", "", "", 1, "coordinator.host", "the coordinator must too"});
  expect_refused_as(kOnHosts + "dds: {loopback_only: true}\n", {"loopback", "", "", 20, "dds.loopback_only", "remove it"});
  expect_refused_as(edited(kOnHosts, "host: 10.0.0.2\n    initial: {q: [0.0", "host: 'bad host'\n    initial: {q: [0.0"),
                    {"bad address", "", "", 15, "robots[2].host", ""});
  expect_refused_as(edited(kOnHosts, "coordinator: {host: 10.0.0.1}", "coordinator: {hots: 10.0.0.1}"),
                    {"typo", "", "", 19, "coordinator.hots", "unknown key"});
}

}  // namespace
}  // namespace robosync::swarm
