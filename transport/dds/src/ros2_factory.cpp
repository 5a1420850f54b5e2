// The run-time choice of backend for the ROS 2 endpoints (ros2.hpp), like dds_factory.cpp.
#include <stdexcept>

#include "robosync/transport/dds_factory.hpp"
#ifdef ROBOSYNC_HAVE_FASTDDS
#include "robosync/transport/ros2_fastdds.hpp"
#endif
#ifdef ROBOSYNC_HAVE_CYCLONEDDS
#include "robosync/transport/ros2_cyclonedds.hpp"
#endif

namespace robosync::transport::ros2 {

namespace {
[[noreturn]] void missing(Middleware m) {
  throw std::runtime_error(std::string("this build has no ") + to_string(m) + " backend for the ROS 2 endpoints");
}
}  // namespace

std::unique_ptr<JointStateWriter> make_joint_state_writer(Middleware m, const DdsConfig& config,
                                                          const std::string& participant_name, const NodeName& node, const std::string& topic,
                                                          std::vector<std::string> joint_names, const MirrorScene& scene) {
#ifdef ROBOSYNC_HAVE_FASTDDS
  if (m == Middleware::FastDds) return make_fastdds_joint_state_writer(config, participant_name, node, topic, std::move(joint_names), scene);
#endif
#ifdef ROBOSYNC_HAVE_CYCLONEDDS
  if (m == Middleware::CycloneDds) {
    return make_cyclonedds_joint_state_writer(config, participant_name, node, topic, std::move(joint_names), scene);
  }
#endif
  (void)config, (void)participant_name, (void)node, (void)topic, (void)joint_names, (void)scene;
  missing(m);
}

std::unique_ptr<JointTrajectoryReader> make_joint_trajectory_reader(Middleware m, const DdsConfig& config,
                                                                    const std::string& participant_name,
                                                                    const NodeName& node,
                                                                    const std::string& topic) {
#ifdef ROBOSYNC_HAVE_FASTDDS
  if (m == Middleware::FastDds) return make_fastdds_joint_trajectory_reader(config, participant_name, node, topic);
#endif
#ifdef ROBOSYNC_HAVE_CYCLONEDDS
  if (m == Middleware::CycloneDds) return make_cyclonedds_joint_trajectory_reader(config, participant_name, node, topic);
#endif
  (void)config, (void)participant_name, (void)node, (void)topic;
  missing(m);
}

std::unique_ptr<JointStateReader> make_joint_state_reader(Middleware m, const DdsConfig& config, const std::string& participant_name,
                                     const NodeName& node, const std::string& topic) {
#ifdef ROBOSYNC_HAVE_FASTDDS
  if (m == Middleware::FastDds) return make_fastdds_joint_state_reader(config, participant_name, node, topic);
#endif
#ifdef ROBOSYNC_HAVE_CYCLONEDDS
  if (m == Middleware::CycloneDds) return make_cyclonedds_joint_state_reader(config, participant_name, node, topic);
#endif
  (void)config, (void)participant_name, (void)node, (void)topic;
  missing(m);
}

std::unique_ptr<Float64ArrayWriter> make_float64_array_writer(Middleware m, const DdsConfig& config, const std::string& participant_name,
                                     const NodeName& node, const std::string& topic) {
#ifdef ROBOSYNC_HAVE_FASTDDS
  if (m == Middleware::FastDds) return make_fastdds_float64_array_writer(config, participant_name, node, topic);
#endif
#ifdef ROBOSYNC_HAVE_CYCLONEDDS
  if (m == Middleware::CycloneDds) return make_cyclonedds_float64_array_writer(config, participant_name, node, topic);
#endif
  (void)config, (void)participant_name, (void)node, (void)topic;
  missing(m);
}

std::unique_ptr<Float64ArrayReader> make_float64_array_reader(Middleware m, const DdsConfig& config, const std::string& participant_name,
                                     const NodeName& node, const std::string& topic) {
#ifdef ROBOSYNC_HAVE_FASTDDS
  if (m == Middleware::FastDds) return make_fastdds_float64_array_reader(config, participant_name, node, topic);
#endif
#ifdef ROBOSYNC_HAVE_CYCLONEDDS
  if (m == Middleware::CycloneDds) return make_cyclonedds_float64_array_reader(config, participant_name, node, topic);
#endif
  (void)config, (void)participant_name, (void)node, (void)topic;
  missing(m);
}

}  // namespace robosync::transport::ros2
