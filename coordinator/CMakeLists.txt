if(TARGET robosync_transport_dds)
  add_executable(robosync-coordinator src/coordinator_main.cpp)
  target_link_libraries(robosync-coordinator PRIVATE robosync_swarm robosync_agent robosync_transport_dds
                        CLI11::CLI11 spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json robosync_warnings)
endif()
