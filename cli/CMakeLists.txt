# The edge of the system: the swarm file format and the in-process simulation live here, so the
# math core never sees YAML or files.
robosync_module(swarm
  SOURCES src/swarm_loader.cpp src/swarm_builder.cpp src/simulation.cpp src/plot.cpp src/run_outputs.cpp src/ros2_trajectory.cpp
    src/experiments/redundant_nullspace.cpp src/experiments/scara_deadband.cpp
  PUBLIC_DEPS robosync::agent robosync::plants robosync::control robosync::transport nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp fmt::fmt spdlog::spdlog)

add_executable(robosync src/main.cpp src/commands/validate.cpp src/commands/sim.cpp src/commands/experiment_group.cpp
  src/commands/launch.cpp src/commands/child_process.cpp src/commands/discovery_servers.cpp src/commands/redundant_nullspace.cpp src/commands/experiment_scara_deadband.cpp)
target_link_libraries(robosync PRIVATE robosync::swarm CLI11::CLI11 spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
                      robosync_warnings)
