#pragma once

// A liveness file for container health checks: with ROBOSYNC_HEALTH_FILE set (the robosync
// image sets it), robosync-agent and robosync-coordinator touch that file from their loops, and
// the image's HEALTHCHECK (docker/robosync-health) calls the container unhealthy when it grows
// older than a few seconds: a process that is alive but stuck is caught, not only a dead one.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "robosync/transport/messages.hpp"

namespace robosync::swarm {

class HealthFile {
 public:
  /// Reads ROBOSYNC_HEALTH_FILE; without it every beat() does nothing.
  HealthFile() {
    if (const char* p = std::getenv("ROBOSYNC_HEALTH_FILE"); p != nullptr && *p != '\0') path_ = p;
  }

  /// Touches the file at most once a second (called every status period from the control loop:
  /// one open/futimens/close, no allocation).
  void beat(transport::TimeNs now) noexcept {
    if (path_.empty() || (last_ != 0 && now - last_ < 1'000'000'000)) return;
    last_ = now;
    const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return;  // a health check that cannot be written fails the check: reported there
    ::futimens(fd, nullptr);
    ::close(fd);
  }

 private:
  std::string path_;
  transport::TimeNs last_ = 0;
};

}  // namespace robosync::swarm
