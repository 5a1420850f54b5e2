robosync_test(transport_test
  SOURCES sim_transport_test.cpp ros2_names_test.cpp impaired_transport_test.cpp peer_slots_test.cpp
    clock_exchange_test.cpp robot_stream_readers_test.cpp
  LIBS robosync::transport
  LABELS unit)

# Replaces the global allocation functions to count them: an executable of its own.
robosync_test(transport_no_allocation_test
  SOURCES impaired_no_allocation_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp
  LIBS robosync::transport
  LABELS unit)
