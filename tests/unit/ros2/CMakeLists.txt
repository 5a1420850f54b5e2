robosync_test(ros2_test
  SOURCES ros2_trajectory_test.cpp fuzz_regression_test.cpp
  LIBS robosync::ros2
  LABELS unit)

# The URDF read back by ROS's own parser (Debian's liburdfdom-dev): an outside judge of it.
find_package(urdfdom REQUIRED)
robosync_test(ros2_urdf_test
  SOURCES urdf_test.cpp
  LIBS robosync::ros2 urdfdom::urdfdom_model
  LABELS unit)
