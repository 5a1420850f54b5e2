// robosync compose's plan and files: addresses, names, the containers' dds section, refusals.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "robosync/deploy/compose.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::deploy {

using namespace swarm;
namespace {

namespace fs = std::filesystem;

std::string slurp_file(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

const fs::path kSource = ROBOSYNC_SOURCE_DIR;

class Compose : public ::testing::Test {
 protected:
  const fs::path file = kSource / "config/docker-three-arms.yaml";
  const SwarmSpec spec = load_swarm_file(file);
};

TEST_F(Compose, TheCoordinatorAndEveryRobotGetTheirOwnFixedAddress) {
  ComposeOptions options;
  options.subnet = "10.77.3.9/24";
  const auto sut = plan_compose(spec, options);
  EXPECT_EQ(sut.subnet, "10.77.3.0/24");
  EXPECT_EQ(sut.gateway, "10.77.3.1");
  ASSERT_EQ(sut.hosts.size(), 4U);
  EXPECT_EQ(sut.hosts[0].service, "coordinator");
  EXPECT_EQ(sut.hosts[0].address, "10.77.3.2");
  EXPECT_EQ(sut.host("arm1").address, "10.77.3.3");
  EXPECT_EQ(sut.host("arm3").address, "10.77.3.5");
  EXPECT_EQ(sut.host("arm2").container, sut.project + "-arm2");
  EXPECT_EQ(sut.network, sut.project + "-net");
}

TEST_F(Compose, TheProjectNameComesFromTheSwarmNameInComposeCharacters) {
  EXPECT_EQ(compose_project_name("Three.Arms-X_1"), "three-arms-x_1");
  EXPECT_EQ(compose_project_name("-lead"), "lead");
  EXPECT_EQ(plan_compose(spec, {}).project, compose_project_name(spec.name));
}

TEST_F(Compose, MalformedOrTooSmallSubnetsAndBadProjectNamesAreRefusedWithTheReason) {
  const auto refused = [&](const std::string& subnet, const std::string& why) {
    ComposeOptions options;
    options.subnet = subnet;
    try {
      (void)plan_compose(spec, options);
      ADD_FAILURE() << subnet << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  refused("10.0.0.0", "no /prefix");
  refused("10.0.0/24", "four decimal parts");
  refused("10.0.0.256/24", "exceeds 255");
  refused("10.0.0.0/30", "outside 8..29");
}

TEST_F(Compose, ASwarmWhoseRobotsNeedRobotProcessesIsRefusedWithTheReason) {
  // compose runs no robosync-robot: the agent would wait for its driver until ready_timeout.
  const auto external = load_swarm_file(kSource / "config/external-hardware.yaml");
  try {
    (void)plan_compose(external, {});
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("robot 'arm2' has plant.robot_process: true"), std::string::npos) << e.what();
  }
}

TEST_F(Compose, ASubnetWithRoomForTheSwarmIsAcceptedAndOneWithoutIsNot) {
  ComposeOptions options;
  options.subnet = "10.0.0.0/29";  // 8 addresses: network, gateway, 5 containers, broadcast
  EXPECT_NO_THROW((void)plan_compose(spec, options));
  SwarmSpec six = spec;
  for (int i = 4; i <= 6; ++i) {
    six.robots.push_back(spec.robots[0]);
    six.robots.back().id = "arm" + std::to_string(i);
  }
  EXPECT_THROW((void)plan_compose(six, options), std::invalid_argument);
}

TEST_F(Compose, TheContainersSwarmFileUsesUdpOnTheirInterfacesAndUnicastPeers) {
  ComposeOptions options;
  options.subnet = "10.77.4.0/24";
  options.domain = 161;
  const auto plan = plan_compose(spec, options);
  const auto sut = YAML::Load(container_swarm_yaml(file, plan, options));
  EXPECT_EQ(sut["name"].as<std::string>(), spec.name);
  EXPECT_EQ(sut["dds"]["domain"].as<int>(), 161);
  EXPECT_EQ(sut["dds"]["transports"].as<std::string>(), "udp");
  EXPECT_FALSE(sut["dds"]["loopback_only"].as<bool>());
  EXPECT_EQ(sut["dds"]["discovery"]["mode"].as<std::string>(), "peers");
  ASSERT_EQ(sut["dds"]["discovery"]["peers"].size(), 4U);
  EXPECT_EQ(sut["dds"]["discovery"]["peers"][3].as<std::string>(), "10.77.4.5");
  // The rest of the file is kept: the loader reads it back as the same swarm on the new domain.
  const fs::path copy = fs::temp_directory_path() / ("robosync-compose-test-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(copy) << container_swarm_yaml(file, plan, options);
  const auto loaded = load_swarm_file(copy);
  fs::remove(copy);
  EXPECT_EQ(loaded.robots.size(), spec.robots.size());
  EXPECT_EQ(loaded.control_period_s, spec.control_period_s);
  EXPECT_EQ(loaded.dds.domain, 161);
  EXPECT_EQ(loaded.dds.discovery.peers.size(), 4U);
}

TEST_F(Compose, AFileThatPlacesItsProcessesOnHostsGetsTheContainersAsItsHosts) {
  // Arrange: the demo file with every robot and the coordinator on a host of a real network.
  std::string text = "\n" + slurp_file(file);
  for (const char* id : {"arm1", "arm2", "arm3"}) {
    const std::string line = std::string("\n  - id: ") + id + "\n";
    const auto at = text.find(line);
    ASSERT_NE(at, std::string::npos) << id;
    text.insert(at + line.size(), "    host: 192.168.10.11\n");
  }
  const fs::path source = fs::temp_directory_path() / ("robosync-compose-hosts-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(source) << text.substr(1) << "coordinator: {host: 192.168.10.11}\n";
  ComposeOptions options;
  options.subnet = "10.77.5.0/24";
  const auto plan = plan_compose(load_swarm_file(source), options);

  // Act
  const fs::path copy = fs::temp_directory_path() / ("robosync-compose-hosts-copy-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(copy) << container_swarm_yaml(source, plan, options);
  const auto loaded = load_swarm_file(copy);
  fs::remove(copy);
  fs::remove(source);

  // Assert: each process's host is its container's address, discovery is compose's.
  EXPECT_EQ(loaded.coordinator_host, plan.host("coordinator").address);
  for (const auto& r : loaded.robots) EXPECT_EQ(r.host, plan.host(r.id).address) << r.id;
  EXPECT_EQ(loaded.dds.discovery.peers.size(), 4U);
}

TEST_F(Compose, TheComposeFileRunsOneContainerPerProcessOnTheSwarmNetworkWithTheResultsMounted) {
  ComposeOptions options;
  options.user = "1000:1000";
  const auto plan = plan_compose(spec, options);
  const auto sut = YAML::Load(compose_yaml(spec, plan, options, "/data/run"));
  ASSERT_EQ(sut["services"].size(), 4U);
  const auto arm2 = sut["services"]["arm2"];
  EXPECT_EQ(arm2["image"].as<std::string>(), "robosync:latest");
  EXPECT_EQ(arm2["container_name"].as<std::string>(), plan.host("arm2").container);
  EXPECT_EQ(arm2["user"].as<std::string>(), "1000:1000");
  EXPECT_EQ(arm2["networks"]["swarm"]["ipv4_address"].as<std::string>(), plan.host("arm2").address);
  EXPECT_EQ(arm2["volumes"][0].as<std::string>(), "/data/run:/results");
  EXPECT_EQ(arm2["command"][0].as<std::string>(), "robosync-agent");
  EXPECT_EQ(arm2["command"][4].as<std::string>(), "arm2");
  EXPECT_EQ(sut["services"]["coordinator"]["command"][0].as<std::string>(), "robosync-coordinator");
  EXPECT_EQ(sut["networks"]["swarm"]["name"].as<std::string>(), plan.network);
  EXPECT_EQ(sut["networks"]["swarm"]["ipam"]["config"][0]["subnet"].as<std::string>(), plan.subnet);
  EXPECT_FALSE(arm2["cgroup_parent"].IsDefined()) << "the engine's default unless asked";
}

TEST_F(Compose, EachContainerCanHaveATopLevelCgroupOfItsOwn) {
  ComposeOptions options;
  options.cgroup_parent_prefix = "/robosync-host";
  const auto sut = YAML::Load(compose_yaml(spec, plan_compose(spec, options), options, "/data/run"));
  EXPECT_EQ(sut["services"]["coordinator"]["cgroup_parent"].as<std::string>(), "/robosync-host0");
  EXPECT_EQ(sut["services"]["arm2"]["cgroup_parent"].as<std::string>(), "/robosync-host2");
}

}  // namespace
}  // namespace robosync::deploy
