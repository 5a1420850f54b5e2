# The Agent step every robot runs, in sim and in its process (processes/agent_main.cpp).
include(sources.cmake)
robosync_module(agent
  SOURCES ${robosync_agent_sources}
  PUBLIC_DEPS robosync::control robosync::transport)
