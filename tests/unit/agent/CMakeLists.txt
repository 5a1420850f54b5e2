robosync_test(agent_test
  SOURCES agent_test.cpp
  LIBS robosync::agent
  LABELS unit)
