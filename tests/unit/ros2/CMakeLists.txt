robosync_test(ros2_test
  SOURCES ros2_trajectory_test.cpp fuzz_regression_test.cpp
  LIBS robosync::ros2
  LABELS unit)
