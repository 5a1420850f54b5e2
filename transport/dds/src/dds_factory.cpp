// The run-time choice of DDS backend. Built after the backends; each is in or out by CMake option.
#include <stdexcept>

#include "robosync/transport/dds_factory.hpp"
#ifdef ROBOSYNC_HAVE_FASTDDS
#include "robosync/transport/fastdds.hpp"
#endif
#ifdef ROBOSYNC_HAVE_CYCLONEDDS
#include "robosync/transport/cyclonedds.hpp"
#endif

namespace robosync::transport {

bool middleware_available(Middleware m) noexcept {
#ifdef ROBOSYNC_HAVE_FASTDDS
  if (m == Middleware::FastDds) return true;
#endif
#ifdef ROBOSYNC_HAVE_CYCLONEDDS
  if (m == Middleware::CycloneDds) return true;
#endif
  (void)m;
  return false;
}

namespace {
[[noreturn]] void missing(Middleware m) {
  throw std::runtime_error(std::string("this build has no ") + to_string(m) +
                           " backend (CMake option ROBOSYNC_WITH_" + (m == Middleware::FastDds ? "FASTDDS" : "CYCLONEDDS") + ")");
}
}  // namespace

std::unique_ptr<AgentEndpoint> make_dds_agent(Middleware m, const DdsConfig& config, const std::string& robot_id,
                                              std::vector<std::string> peers) {
#ifdef ROBOSYNC_HAVE_FASTDDS
  if (m == Middleware::FastDds) return make_fastdds_agent(config, robot_id, std::move(peers));
#endif
#ifdef ROBOSYNC_HAVE_CYCLONEDDS
  if (m == Middleware::CycloneDds) return make_cyclonedds_agent(config, robot_id, std::move(peers));
#endif
  (void)config, (void)robot_id, (void)peers;
  missing(m);
}

std::unique_ptr<CoordinatorChannel> make_dds_coordinator(Middleware m, const DdsConfig& config) {
#ifdef ROBOSYNC_HAVE_FASTDDS
  if (m == Middleware::FastDds) return make_fastdds_coordinator(config);
#endif
#ifdef ROBOSYNC_HAVE_CYCLONEDDS
  if (m == Middleware::CycloneDds) return make_cyclonedds_coordinator(config);
#endif
  (void)config;
  missing(m);
}

}  // namespace robosync::transport
