robosync_test(agent_test
  SOURCES agent_test.cpp task_space_agent_test.cpp prediction_test.cpp fuzz_regression_test.cpp realtime_test.cpp
          hardware_test.cpp
  LIBS robosync::agent
  LABELS unit)

# Replaces the global allocation functions to count them: an executable of its own.
robosync_test(agent_no_allocation_test
  SOURCES no_allocation_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp
  LIBS robosync::agent
  LABELS unit)
