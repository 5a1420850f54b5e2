# robosync as seen by ROS 2: an agent's JointState mirror and the coordinator's JointTrajectory
# input (docs/ros2.md), on the transport's ROS 2 endpoints; a robot's URDF made from its plant.
find_package(tinyxml2 REQUIRED)  # Debian's libtinyxml2-dev (Fast DDS's XML parser too)
robosync_module(ros2
  SOURCES src/ros2_control_hardware.cpp src/ros2_trajectory.cpp src/tf.cpp src/urdf.cpp
  PUBLIC_DEPS robosync::swarm robosync::transport_dds
  PRIVATE_DEPS spdlog::spdlog tinyxml2::tinyxml2 fmt::fmt)
