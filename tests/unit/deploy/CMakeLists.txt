robosync_test(deploy_test
  SOURCES compose_test.cpp security_test.cpp launch_set_test.cpp fuzz_regression_test.cpp
  LIBS robosync::deploy yaml-cpp
  LABELS unit)
