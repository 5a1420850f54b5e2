robosync_test(plants_test
  SOURCES planar_arm_test.cpp simulator_test.cpp
  LIBS robosync::plants
  LABELS unit)
