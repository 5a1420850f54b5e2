robosync_test(control_test
  SOURCES trajectory_test.cpp coupling_test.cpp pd_plus_test.cpp metrics_test.cpp optimal_torque_test.cpp
    sliding_mode_test.cpp waypoint_trajectory_test.cpp
  LIBS robosync::control
  LABELS unit)

# Replaces the global operator new to count allocations, so it gets an executable of its own.
robosync_test(control_no_allocation_test
  SOURCES no_allocation_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp
  LIBS robosync::control
  LABELS unit)
