robosync_test(record_test
  SOURCES record_test.cpp fuzz_regression_test.cpp
  LIBS robosync::record
  LABELS unit)

# Replaces the global allocation functions to count them: an executable of its own.
robosync_test(record_no_allocation_test
  SOURCES no_allocation_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp
  LIBS robosync::record
  LABELS unit)
