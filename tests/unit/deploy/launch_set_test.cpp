// Which processes a `robosync launch` starts here: all, those named by --robots, or, in a file
// that places its processes on hosts, those placed on this machine's addresses; what it reports of
// a dead agent, and the runtime keys that say whether it starts one again.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "robosync/deploy/launch.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "support/small_swarm.hpp"

namespace robosync::deploy {
namespace {

/// A two-robot swarm; `arm1_host` etc. empty: the file names no hosts.
swarm::SwarmSpec swarm_on(const std::string& arm1_host, const std::string& arm2_host, const std::string& coordinator_host) {
  std::string text = test_support::small_swarm("launch-set", test_support::two_robots(arm1_host, arm2_host));
  if (!coordinator_host.empty()) text += "coordinator: {host: " + coordinator_host + "}\n";
  return swarm::load_swarm_text(text, "launch-set.yaml");
}

TEST(LaunchSet, WithoutHostsOrRobotsEveryProcessRunsHere) {
  const auto set = launch_set(swarm_on("", "", ""), {});
  EXPECT_EQ(set.robots, (std::vector<std::string>{"arm1", "arm2"}));
  EXPECT_TRUE(set.coordinator);
  EXPECT_TRUE(set.whole_swarm);
}

TEST(LaunchSet, AFileOnHostsStartsWhatItPlacesOnThisMachinesAddresses) {
  // 127.0.0.1 is every machine's; 203.0.113.1 (TEST-NET-3, RFC 5737) is none's.
  const auto here = launch_set(swarm_on("127.0.0.1", "203.0.113.1", "127.0.0.1"), {});
  EXPECT_EQ(here.robots, (std::vector<std::string>{"arm1"}));
  EXPECT_TRUE(here.coordinator);
  EXPECT_FALSE(here.whole_swarm);
  const auto other = launch_set(swarm_on("203.0.113.1", "127.0.0.1", "203.0.113.1"), {});
  EXPECT_EQ(other.robots, (std::vector<std::string>{"arm2"}));
  EXPECT_FALSE(other.coordinator);
  LaunchOptions by_hand;
  by_hand.robots = {"arm2"};
  by_hand.coordinator = true;
  const auto chosen = launch_set(swarm_on("127.0.0.1", "203.0.113.1", "127.0.0.1"), by_hand);
  EXPECT_EQ(chosen.robots, (std::vector<std::string>{"arm2"})) << "--robots wins over the hosts";
}

TEST(LaunchSet, AFileThatPlacesNothingHereIsRefusedWithThisMachinesAddresses) {
  try {
    (void)launch_set(swarm_on("203.0.113.1", "203.0.113.2", "203.0.113.1"), {});
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("places no process on this host"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("127.0.0.1"), std::string::npos) << e.what();
  }
}

TEST(DeathMessage, AVendorsAssertionIsTheCauseReportedNotTheLogsLastLine) {
  // Fast DDS 2.9.1's abort as docs/dds-topic-layout.md recorded it, in glibc's assert format.
  const auto log = std::filesystem::temp_directory_path() / ("robosync-death-" + std::to_string(::getpid()) + ".log");
  std::ofstream(log) << "[info] agent arm2: pid 4242 on fastdds DDS domain 183\n"
                        "robosync-agent: ./src/cpp/rtps/builtin/discovery/participant/PDP.cpp:1140: void "
                        "eprosima::fastrtps::rtps::PDP::check_remote_participant_liveliness(ParticipantProxyData*): "
                        "Assertion `GUID_t::unknown() != remote_participant->m_guid' failed.\n"
                        "\n";
  EXPECT_NE(death_message(log).find("PDP.cpp:1140"), std::string::npos) << death_message(log);
  std::ofstream(log) << "[robosync] [error] agent arm2: cannot create the DDS participant\n[info] agent arm2: abort-test swarm\n";
  EXPECT_EQ(death_message(log), "[robosync] [error] agent arm2: cannot create the DDS participant");
  std::ofstream(log) << "[info] agent arm2: swarm 'abort-restart', t = 1.00 s\n[info] agent arm2: t = 2.00 s\n";
  EXPECT_EQ(death_message(log), "") << "no line reads like a cause (a word such as abort in a name is none)";
  std::filesystem::remove(log);
  EXPECT_EQ(death_message(log), "") << "no log";
}

TEST(SwarmFileRuntime, RestartIsNeverOrOnFailure) {
  auto text = test_support::small_swarm("restart", test_support::two_robots("", ""));
  EXPECT_FALSE(swarm::load_swarm_text(text, "r.yaml").runtime.restart_on_failure);
  const auto on = swarm::load_swarm_text(text + "runtime: {restart: on-failure, max_restarts: 5}\n", "r.yaml");
  EXPECT_TRUE(on.runtime.restart_on_failure);
  EXPECT_EQ(on.runtime.max_restarts, 5);
  try {
    (void)swarm::load_swarm_text(text + "runtime: {restart: always}\n", "r.yaml");
    ADD_FAILURE() << "restart: always accepted";
  } catch (const swarm::SwarmFileError& e) {
    EXPECT_NE(std::string(e.what()).find("runtime.restart"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace robosync::deploy
