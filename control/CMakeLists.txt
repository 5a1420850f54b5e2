robosync_module(control
  SOURCES src/trajectory.cpp src/coupling.cpp src/pd_plus.cpp src/metrics.cpp src/optimal_torque.cpp src/tracker.cpp
    src/sliding_mode.cpp src/waypoint_trajectory.cpp
  PUBLIC_DEPS Eigen3::Eigen robosync::plants)
