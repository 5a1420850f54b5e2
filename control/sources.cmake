# The module's sources, relative to this folder (read here and by tests/fuzz/).
set(robosync_control_sources src/trajectory.cpp src/coupling.cpp src/pd_plus.cpp src/metrics.cpp src/optimal_torque.cpp
  src/tracker.cpp src/sliding_mode.cpp src/waypoint_trajectory.cpp)
