if(ROBOSYNC_WITH_FASTDDS)
  add_executable(robosync-coordinator src/coordinator_main.cpp)
  target_link_libraries(robosync-coordinator PRIVATE robosync_swarm robosync_agent robosync_transport_fastdds
                        CLI11::CLI11 spdlog::spdlog fmt::fmt robosync_warnings)
endif()
