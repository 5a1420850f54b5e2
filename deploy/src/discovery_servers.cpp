#include "robosync/deploy/discovery_servers.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "robosync/deploy/proc_net.hpp"
#include "robosync/deploy/spawn.hpp"

namespace robosync::deploy {

namespace {

std::string tail_of(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last.empty() ? "(no output)" : last;
}

}  // namespace

DiscoveryServers::DiscoveryServers(const std::vector<transport::DiscoveryServer>& servers,
                                   const std::filesystem::path& log_dir) {
  const auto tool = find_on_path("fast-discovery-server");
  if (!tool) {
    throw std::runtime_error(
        "dds.discovery: mode server needs the fast-discovery-server tool (Debian package fastdds-tools), not on PATH; "
        "install it, or start the servers yourself and set dds.discovery.start_server: false");
  }
  for (const auto& s : servers) {
    if (udp_port_bound(s.port)) {
      stop();
      throw std::runtime_error("dds.discovery: UDP port " + std::to_string(s.port) + " of discovery server " +
                               std::to_string(s.id) + " is taken (another server or swarm?): choose another port, or set "
                               "start_server: false to use the server already running there");
    }
    const auto log = log_dir / ("discovery-server-" + std::to_string(s.id) + ".log");
    running_.push_back({s, spawn(*tool, {"-i", std::to_string(s.id), "-l", s.address, "-p", std::to_string(s.port)}, log)});
  }
  // Listening on its port is what a client needs; a server that cannot bind exits at once.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (auto& r : running_) {
    while (!udp_port_bound(r.server.port)) {
      const auto log = log_dir / ("discovery-server-" + std::to_string(r.server.id) + ".log");
      if (!failed().empty() || std::chrono::steady_clock::now() > deadline) {
        const std::string why = failed().empty() ? "does not listen on its port after 5 s" : failed();
        stop();
        throw std::runtime_error("dds.discovery: discovery server " + std::to_string(r.server.id) + " at " +
                                 r.server.address + ":" + std::to_string(r.server.port) + " " + why + "; " +
                                 log.string() + ": " + tail_of(log));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
}

DiscoveryServers::~DiscoveryServers() { stop(); }

std::string DiscoveryServers::failed() {
  std::string out;
  for (auto& r : running_) {
    if (r.alive && ::waitpid(r.pid, &r.status, WNOHANG) == r.pid) r.alive = false;
    if (!r.alive) {
      out += (out.empty() ? "" : ", ") + std::string("id ") + std::to_string(r.server.id) + " (pid " +
             std::to_string(r.pid) + ") " + describe_exit(r.status);
    }
  }
  return out;
}

void DiscoveryServers::stop() {
  for (auto& r : running_) {
    if (r.alive) ::kill(r.pid, SIGTERM);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  for (auto& r : running_) {
    while (r.alive) {
      if (::waitpid(r.pid, &r.status, WNOHANG) == r.pid) {
        r.alive = false;
      } else if (std::chrono::steady_clock::now() > deadline) {
        ::kill(r.pid, SIGKILL);
        ::waitpid(r.pid, &r.status, 0);
        r.alive = false;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
  }
  running_.clear();
}

}  // namespace robosync::deploy
