#pragma once

// The Fast DDS Discovery Servers of a swarm in `dds.discovery: {mode: server}`, run by
// `robosync launch` for as long as the run lasts (the `fast-discovery-server` tool of Debian's
// fastdds-tools).

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

#include "robosync/transport/dds.hpp"

namespace robosync::deploy {

class DiscoveryServers {
 public:
  /// Starts one server per entry, logging to DIR/discovery-server-<id>.log, and waits until
  /// each listens on its port. Throws std::runtime_error naming the server, its log and what
  /// went wrong (tool missing, port taken, exited).
  DiscoveryServers(const std::vector<transport::DiscoveryServer>& servers, const std::filesystem::path& log_dir);
  /// Terminates the servers (SIGTERM, then SIGKILL after a second).
  ~DiscoveryServers();
  DiscoveryServers(const DiscoveryServers&) = delete;
  DiscoveryServers& operator=(const DiscoveryServers&) = delete;

  /// Servers that are not running any more ("id 0 (pid 123) exited with status 1"), empty when
  /// all run.
  [[nodiscard]] std::string failed();

 private:
  struct Running {
    transport::DiscoveryServer server;
    pid_t pid = -1;
    bool alive = true;
    int status = 0;
  };
  void stop();
  std::vector<Running> running_;
};

}  // namespace robosync::deploy
