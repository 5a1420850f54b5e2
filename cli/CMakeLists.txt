# The command line only: one file per command that parses its options, calls a module and prints.
add_executable(robosync src/main.cpp src/commands/validate.cpp src/commands/sim.cpp src/commands/experiment_group.cpp
  src/commands/launch.cpp src/commands/redundant_nullspace.cpp src/commands/experiment_scara_deadband.cpp
  src/commands/latency.cpp src/commands/scale.cpp src/commands/sweep.cpp src/commands/report.cpp src/commands/compose.cpp
  src/commands/security.cpp src/commands/summarize.cpp src/commands/urdf.cpp
  src/commands/replay.cpp)
target_link_libraries(robosync PRIVATE robosync::lab robosync::deploy robosync::swarm robosync::ros2 CLI11::CLI11 spdlog::spdlog fmt::fmt
                      nlohmann_json::nlohmann_json robosync_warnings)
