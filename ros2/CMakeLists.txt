# robosync as seen by ROS 2: an agent's JointState mirror and the coordinator's JointTrajectory
# input (docs/ros2.md), on the transport's ROS 2 endpoints.
robosync_module(ros2
  SOURCES src/ros2_trajectory.cpp
  PUBLIC_DEPS robosync::swarm robosync::transport_dds
  PRIVATE_DEPS spdlog::spdlog)
