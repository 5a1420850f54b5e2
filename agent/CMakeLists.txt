robosync_module(agent
  SOURCES src/agent.cpp
  PUBLIC_DEPS robosync::control robosync::transport)
