#pragma once

// What this host's sockets are bound to, read from /proc: header-only, so tests that run the
// robosync executables (and do not link the CLI library) ask the same question the CLI does.

#include <fstream>
#include <sstream>
#include <string>

namespace robosync::deploy {

/// True when some IPv4 UDP socket on this host (network namespace) is bound to `port`.
inline bool udp_port_bound(int port) {
  // /proc/net/udp: "sl local_address rem_address ..." with local_address HEXIP:HEXPORT.
  std::ifstream in("/proc/net/udp");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string sl, local;
    fields >> sl >> local;
    const auto colon = local.find(':');
    if (colon != std::string::npos && std::stoi(local.substr(colon + 1), nullptr, 16) == port) return true;
  }
  return false;
}

}  // namespace robosync::deploy
