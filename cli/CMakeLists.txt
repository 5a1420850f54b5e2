# The edge of the system: the swarm file format and the in-process simulation live here, so the
# math core never sees YAML or files.
robosync_module(swarm
  SOURCES src/swarm_loader.cpp src/swarm_builder.cpp src/simulation.cpp src/plot.cpp src/run_outputs.cpp src/run_summary.cpp src/compose.cpp src/spawn.cpp src/ros2_trajectory.cpp src/security.cpp src/security_init.cpp
    src/experiments/redundant_nullspace.cpp src/experiments/scara_deadband.cpp
  PUBLIC_DEPS robosync::agent robosync::plants robosync::control robosync::transport nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp fmt::fmt spdlog::spdlog)
# `robosync security init` makes keys, certificates and S/MIME documents with libcrypto.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(robosync_swarm PRIVATE OpenSSL::Crypto)

# `robosync latency`: the ping-pong paths. The raw vendor paths use the backends' generated wire
# types and their internal QoS headers (transport/*/src/*_qos.hpp), so they share the QoS by
# construction; nothing else of the backends is in their data path.
add_library(robosync_latency STATIC src/latency/latency_run.cpp src/latency/udp_pingpong.cpp
  src/latency/robosync_pingpong.cpp)
target_link_libraries(robosync_latency PUBLIC robosync::swarm PRIVATE robosync::transport_dds spdlog::spdlog fmt::fmt
                      robosync_warnings)
# One library per vendor: both generators name their header robosync.h.
if(TARGET robosync_fastdds_types)
  add_library(robosync_latency_fastdds STATIC src/latency/fastdds_pingpong.cpp)
  target_link_libraries(robosync_latency_fastdds PRIVATE robosync::agent robosync_fastdds_types robosync::transport
                        robosync_warnings)
  target_include_directories(robosync_latency_fastdds PRIVATE ${PROJECT_SOURCE_DIR}/transport/fastdds/src)
  target_link_libraries(robosync_latency PRIVATE robosync_latency_fastdds)
  target_compile_definitions(robosync_latency PRIVATE ROBOSYNC_HAVE_FASTDDS)
endif()
if(TARGET robosync_cyclonedds_types)
  add_library(robosync_latency_cyclonedds STATIC src/latency/cyclonedds_pingpong.cpp)
  target_link_libraries(robosync_latency_cyclonedds PRIVATE robosync::agent robosync_cyclonedds_types
                        robosync::transport_cyclonedds robosync_warnings)
  target_include_directories(robosync_latency_cyclonedds PRIVATE ${PROJECT_SOURCE_DIR}/transport/cyclonedds/src)
  target_link_libraries(robosync_latency PRIVATE robosync_latency_cyclonedds)
  target_compile_definitions(robosync_latency PRIVATE ROBOSYNC_HAVE_CYCLONEDDS)
endif()

add_executable(robosync src/main.cpp src/commands/validate.cpp src/commands/sim.cpp src/commands/experiment_group.cpp
  src/commands/launch.cpp src/commands/discovery_servers.cpp src/commands/redundant_nullspace.cpp src/commands/experiment_scara_deadband.cpp
  src/commands/latency.cpp src/commands/scale.cpp src/commands/sweep.cpp src/commands/report.cpp src/commands/compose.cpp
  src/commands/security.cpp src/report.cpp src/scale.cpp src/sweep.cpp)
# yaml-cpp: `robosync sweep` writes each point's swarm file from the user's.
target_link_libraries(robosync PRIVATE robosync::swarm robosync_latency CLI11::CLI11 spdlog::spdlog fmt::fmt
                      nlohmann_json::nlohmann_json yaml-cpp robosync_warnings)
