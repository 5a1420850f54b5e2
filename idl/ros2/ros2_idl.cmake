# The ROS 2 message types robosync speaks (docs/ros2.md), as paths under idl/ros2/, laid out as
# rosidl lays out its .idl files (<package>/msg/<Message>.idl), so `#include
# "std_msgs/msg/Header.idl"` resolves and the generated headers include each other the same way.
set(ROBOSYNC_ROS2_IDL_DIR ${CMAKE_CURRENT_LIST_DIR})
set(ROBOSYNC_ROS2_IDL
  builtin_interfaces/msg/Time
  builtin_interfaces/msg/Duration
  std_msgs/msg/Header
  sensor_msgs/msg/JointState
  trajectory_msgs/msg/JointTrajectoryPoint
  trajectory_msgs/msg/JointTrajectory
  rmw_dds_common/msg/Gid
  rmw_dds_common/msg/NodeEntitiesInfo
  rmw_dds_common/msg/ParticipantEntitiesInfo
  std_msgs/msg/String
  geometry_msgs/msg/Vector3
  geometry_msgs/msg/Quaternion
  geometry_msgs/msg/Transform
  geometry_msgs/msg/TransformStamped
  tf2_msgs/msg/TFMessage
  std_msgs/msg/MultiArrayDimension
  std_msgs/msg/MultiArrayLayout
  std_msgs/msg/Float64MultiArray)
