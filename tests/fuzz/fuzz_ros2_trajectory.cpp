// libFuzzer target: a JointTrajectory from ROS 2 through the coordinator's planner
// (ros2_trajectory_check.hpp says what must hold).
#include <cstddef>
#include <cstdint>

#include "ros2_trajectory_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  robosync::fuzz::check_ros2_trajectory(data, size);
  return 0;
}
