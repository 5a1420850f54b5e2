# What robosync measures about itself: the seed experiments, latency, scale, sweep, the report.
robosync_module(lab
  SOURCES src/experiments/redundant_nullspace.cpp src/experiments/scara_deadband.cpp src/report.cpp src/scale.cpp src/udp_floor.cpp
    src/sweep.cpp src/latency/latency_run.cpp src/latency/udp_pingpong.cpp src/latency/robosync_pingpong.cpp
  PUBLIC_DEPS robosync::swarm robosync::deploy robosync::plot
  PRIVATE_DEPS robosync::transport_dds spdlog::spdlog fmt::fmt yaml-cpp)

# `robosync latency`'s raw vendor paths use the backends' generated wire types and their internal
# QoS headers (transport/*/src/*_qos.hpp), so they share the QoS by construction; nothing else of
# the backends is in their data path. One library per vendor: both generators name their header
# robosync.h.
if(TARGET robosync_fastdds_types)
  add_library(robosync_lab_latency_fastdds STATIC src/latency/fastdds_pingpong.cpp)
  target_link_libraries(robosync_lab_latency_fastdds PRIVATE robosync::agent robosync_fastdds_types robosync::transport
                        robosync_warnings)
  target_include_directories(robosync_lab_latency_fastdds PRIVATE ${PROJECT_SOURCE_DIR}/transport/fastdds/src)
  target_link_libraries(robosync_lab PRIVATE robosync_lab_latency_fastdds)
  target_compile_definitions(robosync_lab PRIVATE ROBOSYNC_HAVE_FASTDDS)
endif()
if(TARGET robosync_cyclonedds_types)
  add_library(robosync_lab_latency_cyclonedds STATIC src/latency/cyclonedds_pingpong.cpp)
  target_link_libraries(robosync_lab_latency_cyclonedds PRIVATE robosync::agent robosync_cyclonedds_types
                        robosync::transport_cyclonedds robosync_warnings)
  target_include_directories(robosync_lab_latency_cyclonedds PRIVATE ${PROJECT_SOURCE_DIR}/transport/cyclonedds/src)
  target_link_libraries(robosync_lab PRIVATE robosync_lab_latency_cyclonedds)
  target_compile_definitions(robosync_lab PRIVATE ROBOSYNC_HAVE_CYCLONEDDS)
endif()
