robosync_test(control_test
  SOURCES trajectory_test.cpp coupling_test.cpp pd_plus_test.cpp metrics_test.cpp
  LIBS robosync::control
  LABELS unit)
