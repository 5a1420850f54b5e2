#pragma once

// The run-time choice of DDS backend: the factories that create a robosync endpoint or a ROS 2
// endpoint on Fast DDS or Cyclone DDS, whichever this build has (library robosync_transport_dds).
// Kept out of dds.hpp and ros2.hpp so that the interface library declares nothing it does not
// define and names no vendor.

#include <memory>
#include <string>
#include <vector>

#include "robosync/transport/dds.hpp"
#include "robosync/transport/ros2.hpp"

namespace robosync::transport {

/// Whether this build has the backend (a CMake option may leave one out).
[[nodiscard]] bool middleware_available(Middleware m) noexcept;

/// Creates the participant of robot `robot_id` coupled to `peers` on middleware `m`. Throws
/// std::runtime_error saying which entity the vendor refused to create, or that the backend is
/// not in this build.
[[nodiscard]] std::unique_ptr<AgentEndpoint> make_dds_agent(Middleware m, const DdsConfig& config,
                                                            const std::string& robot_id,
                                                            std::vector<std::string> peers);
/// Creates the coordinator's participant on middleware `m`.
[[nodiscard]] std::unique_ptr<CoordinatorChannel> make_dds_coordinator(Middleware m, const DdsConfig& config);

namespace ros2 {

/// A participant of its own on `config`'s domain and transports (its partition is ignored: ROS
/// 2 uses none) with a JointState writer on DDS topic `topic`. `participant_name` is what DDS
/// tools show; the participant announces ROS 2 node `node` with that writer in the ROS graph
/// (ros_discovery_info), so `ros2 node list` and `ros2 node info` show it. Throws std::runtime_error when the vendor refuses an entity or the backend is not
/// in this build, std::invalid_argument for more than 100 joints or a name over 255 characters
/// (the sizes the generated Fast DDS type preallocates). `scene`: the robot_description, /tf_static
/// and /tf writers of the same node, when not empty.
[[nodiscard]] std::unique_ptr<JointStateWriter> make_joint_state_writer(Middleware m, const DdsConfig& config,
                                                                        const std::string& participant_name,
                                                                        const NodeName& node,
                                                                        const std::string& topic,
                                                                        std::vector<std::string> joint_names,
    const MirrorScene& scene = {});
/// A participant of its own with a JointTrajectory reader on DDS topic `topic`.
[[nodiscard]] std::unique_ptr<JointTrajectoryReader> make_joint_trajectory_reader(Middleware m, const DdsConfig& config,
                                                                                  const std::string& participant_name,
                                                                                  const NodeName& node,
                                                                                  const std::string& topic);

/// A participant of its own with a JointState reader on DDS topic `topic` (a driver's
/// joint_states), announcing node `node` with it.
[[nodiscard]] std::unique_ptr<JointStateReader> make_joint_state_reader(Middleware m, const DdsConfig& config,
                                                                        const std::string& participant_name,
                                                                        const NodeName& node, const std::string& topic);
/// A participant of its own with a Float64MultiArray writer on DDS topic `topic` (a forward
/// command controller's commands). Throws std::invalid_argument for more than 100 entries' worth of joints.
[[nodiscard]] std::unique_ptr<Float64ArrayWriter> make_float64_array_writer(Middleware m, const DdsConfig& config,
                                                                            const std::string& participant_name,
                                                                            const NodeName& node, const std::string& topic);
/// A participant of its own with a Float64MultiArray reader on DDS topic `topic`.
[[nodiscard]] std::unique_ptr<Float64ArrayReader> make_float64_array_reader(Middleware m, const DdsConfig& config,
                                                                            const std::string& participant_name,
                                                                            const NodeName& node, const std::string& topic);

}  // namespace ros2

}  // namespace robosync::transport
