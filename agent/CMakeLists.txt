robosync_module(agent
  SOURCES src/agent.cpp src/realtime.cpp src/sample_check.cpp
  PUBLIC_DEPS robosync::control robosync::transport)

if(TARGET robosync_transport_dds)
  add_executable(robosync-agent src/agent_main.cpp)
  target_link_libraries(robosync-agent PRIVATE robosync_swarm robosync_transport_dds CLI11::CLI11 spdlog::spdlog
                        fmt::fmt nlohmann_json::nlohmann_json robosync_warnings)
endif()
