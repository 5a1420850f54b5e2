robosync_test(transport_test
  SOURCES sim_transport_test.cpp ros2_names_test.cpp peer_slots_test.cpp
  LIBS robosync::transport
  LABELS unit)
