# Google Benchmark: one control step (PD+ + RK4 plant step), generic vs closed-form 2-link, and
# the bare plant kernels. Run: robosync_bench_step --benchmark_min_time=1
add_executable(robosync_bench_step control_step_bench.cpp)
target_link_libraries(robosync_bench_step PRIVATE benchmark::benchmark robosync::plants robosync::control
                                                  robosync_warnings)

if(ROBOSYNC_BUILD_TESTS)
  # Smoke test only (each benchmark runs briefly): catches a bench that no longer builds or crashes.
  add_test(NAME bench_control_step_smoke COMMAND robosync_bench_step --benchmark_min_time=0.01)
  set_tests_properties(bench_control_step_smoke PROPERTIES LABELS bench)
endif()

# What recording costs a step (docs/record.md). Run: robosync_bench_record --benchmark_repetitions=7
add_executable(robosync_bench_record record_bench.cpp)
target_link_libraries(robosync_bench_record PRIVATE benchmark::benchmark robosync::record robosync::swarm robosync_warnings)
target_include_directories(robosync_bench_record PRIVATE ${PROJECT_SOURCE_DIR}/tests)
if(ROBOSYNC_BUILD_TESTS)
  add_test(NAME bench_record_smoke COMMAND robosync_bench_record --benchmark_min_time=0.01)
  set_tests_properties(bench_record_smoke PROPERTIES LABELS bench)
endif()

# DDS topic-layout measurement (one keyed topic vs one unkeyed topic per robot), Fast DDS only.
# Run: robosync_dds_topic_layout --out DIR   (docs/dds-topic-layout.md has the figures).
if(ROBOSYNC_WITH_FASTDDS AND TARGET robosync_fastdds_types)
  # The unkeyed variant of the state type lives in bench/layout.idl, generated like idl/robosync.idl.
  set(layout_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
  set(layout_gen_sources ${layout_gen}/layout.cxx ${layout_gen}/layoutPubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${layout_gen_sources} ${layout_gen}/layout.h ${layout_gen}/layoutPubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${layout_gen} ${layout_gen}/tmp  # -t: see transport/fastdds
    COMMAND ${FASTDDSGEN} -d ${layout_gen} -t ${layout_gen}/tmp -replace ${CMAKE_CURRENT_SOURCE_DIR}/layout.idl
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/layout.idl
    COMMENT "fastddsgen: generating the bench's unkeyed state type from bench/layout.idl"
    VERBATIM)
  add_library(robosync_bench_layout_types STATIC ${layout_gen_sources})
  target_include_directories(robosync_bench_layout_types SYSTEM PUBLIC ${layout_gen})
  target_link_libraries(robosync_bench_layout_types PUBLIC fastrtps fastcdr)

  add_executable(robosync_dds_topic_layout dds_topic_layout.cpp)
  target_link_libraries(robosync_dds_topic_layout PRIVATE robosync_fastdds_types robosync_bench_layout_types
                                                          fastrtps nlohmann_json::nlohmann_json robosync_warnings)
  if(ROBOSYNC_BUILD_TESTS)
    # Smoke only: it runs, stops by itself and writes its JSON. No timing assertions.
    set(layout_smoke ${CMAKE_CURRENT_BINARY_DIR}/dds_topic_layout_smoke)
    add_test(NAME bench_dds_topic_layout_smoke
             COMMAND sh -c "rm -rf \"$1\" && \"$0\" --seconds 1 --agents 3 --repeats 1 --out \"$1\" && test -s \"$1/summary.json\""
                     $<TARGET_FILE:robosync_dds_topic_layout> ${layout_smoke})
    # It starts DDS agent processes at 1 kHz: never beside the process tests.
    set_tests_properties(bench_dds_topic_layout_smoke PROPERTIES LABELS bench TIMEOUT 90 RESOURCE_LOCK dds_processes)
  endif()
endif()

# The ROS 2 mirror's cost next to the state publish every step already pays (docs/ros2.md).
# Run: robosync_bench_ros2_mirror --benchmark_min_time=2 --benchmark_repetitions=3
if(ROBOSYNC_WITH_FASTDDS AND ROBOSYNC_WITH_CYCLONEDDS)
  add_executable(robosync_bench_ros2_mirror ros2_mirror_bench.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
  target_include_directories(robosync_bench_ros2_mirror PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(robosync_bench_ros2_mirror PRIVATE benchmark::benchmark robosync::transport_dds
                        robosync_cyclonedds_ros2_types robosync_warnings)
  if(ROBOSYNC_BUILD_TESTS)
    add_test(NAME bench_ros2_mirror_smoke COMMAND robosync_bench_ros2_mirror --benchmark_min_time=0.01)
    set_tests_properties(bench_ros2_mirror_smoke PROPERTIES LABELS bench TIMEOUT 90 RESOURCE_LOCK dds_processes)
  endif()
endif()
