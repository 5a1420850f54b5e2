robosync_test(transport_test
  SOURCES sim_transport_test.cpp
  LIBS robosync::transport
  LABELS unit)
