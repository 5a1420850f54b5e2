robosync_test(deploy_test
  SOURCES compose_test.cpp security_test.cpp
  LIBS robosync::deploy yaml-cpp
  LABELS unit)
