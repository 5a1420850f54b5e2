robosync_test(plants_test
  SOURCES planar_arm_test.cpp rigid_body_model_test.cpp simulator_test.cpp
  LIBS robosync::plants
  LABELS unit)

# Its own executable: it replaces the global operator new and interposes malloc.
robosync_test(plants_no_allocation_test
  SOURCES no_allocation_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp
  LIBS robosync::plants
  LABELS unit)
