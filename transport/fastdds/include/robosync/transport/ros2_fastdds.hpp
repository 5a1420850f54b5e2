#pragma once

// The Fast DDS side of ros2.hpp (chosen through make_joint_state_writer & co.). No Fast DDS header here.

#include <memory>
#include <string>
#include <vector>

#include "robosync/transport/ros2.hpp"

namespace robosync::transport::ros2 {

[[nodiscard]] std::unique_ptr<JointStateWriter> make_fastdds_joint_state_writer(const DdsConfig& config,
                                                                                const std::string& participant_name,
                                                                                const NodeName& node,
                                                                                const std::string& topic,
                                                                                std::vector<std::string> joint_names,
    const MirrorScene& scene = {});
[[nodiscard]] std::unique_ptr<JointTrajectoryReader> make_fastdds_joint_trajectory_reader(const DdsConfig& config,
                                                                                          const std::string& participant_name,
                                                                                          const NodeName& node,
                                                                                          const std::string& topic);

[[nodiscard]] std::unique_ptr<JointStateReader> make_fastdds_joint_state_reader(const DdsConfig& config,
                                                                                const std::string& participant_name,
                                                                                const NodeName& node,
                                                                                const std::string& topic);
[[nodiscard]] std::unique_ptr<Float64ArrayWriter> make_fastdds_float64_array_writer(const DdsConfig& config,
                                                                                    const std::string& participant_name,
                                                                                    const NodeName& node,
                                                                                    const std::string& topic);
[[nodiscard]] std::unique_ptr<Float64ArrayReader> make_fastdds_float64_array_reader(const DdsConfig& config,
                                                                                    const std::string& participant_name,
                                                                                    const NodeName& node,
                                                                                    const std::string& topic);

}  // namespace robosync::transport::ros2
