# The swarm's long-running processes: robosync-agent (one robot: its arm, its Agent step, its
# DDS endpoint, its ROS 2 mirror), robosync-coordinator (start barrier, q_d stream,
# monitoring) and robosync-robot (a simulated arm behind ros2_control's topics, docs/hardware.md). They read the swarm file (swarm/) and talk DDS (transport/); they never use
# deploy/, lab/ or cli/ (cmake/robosync_layout.cmake).
if(TARGET robosync_transport_dds)
  add_executable(robosync-agent agent_main.cpp)
  target_link_libraries(robosync-agent PRIVATE robosync::swarm robosync::ros2 robosync::transport_dds CLI11::CLI11
                        spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json robosync_warnings)
  add_executable(robosync-coordinator coordinator_main.cpp)
  target_link_libraries(robosync-coordinator PRIVATE robosync::swarm robosync::ros2 robosync::transport_dds
                        CLI11::CLI11 spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json robosync_warnings)
  add_executable(robosync-robot robot_main.cpp)
  target_link_libraries(robosync-robot PRIVATE robosync::swarm robosync::transport_dds CLI11::CLI11
                        spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json robosync_warnings)
endif()
