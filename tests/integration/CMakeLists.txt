# Runs the real `robosync` executable as a separate process, as a user would.
robosync_test(sim_cli_test
  SOURCES sim_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(sim_cli_test PRIVATE ROBOSYNC_BIN="$<TARGET_FILE:robosync>")
add_dependencies(sim_cli_test robosync)

# Records and replays of `robosync sim` runs (docs/record.md): the real executable, no DDS.
robosync_test(replay_cli_test
  SOURCES replay_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(replay_cli_test PRIVATE ROBOSYNC_BIN="$<TARGET_FILE:robosync>")
add_dependencies(replay_cli_test robosync)

# A test executable that runs robosync's processes: the paths of the four executables (built
# first), the source tree, one at a time with the other process tests (their CPU load and DDS
# domains); LIBS beyond JSON and GoogleTest, the ctest TIMEOUT in seconds.
function(robosync_process_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main
                        robosync_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    ROBOSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROBOSYNC_BIN="$<TARGET_FILE:robosync>"
    ROBOSYNC_AGENT_BIN="$<TARGET_FILE:robosync-agent>"
    ROBOSYNC_COORDINATOR_BIN="$<TARGET_FILE:robosync-coordinator>"
    ROBOSYNC_ROBOT_BIN="$<TARGET_FILE:robosync-robot>")
  add_dependencies(${name} robosync robosync-agent robosync-coordinator robosync-robot)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS process RESOURCE_LOCK dds_processes TIMEOUT ${ARG_TIMEOUT})
endfunction()

# Real agent and coordinator processes on Fast DDS. They load the CPU (four 1 kHz loops), so they
# run one at a time.
if(ROBOSYNC_WITH_FASTDDS)
  robosync_process_test(processes_test LIBS robosync::transport_dds TIMEOUT 180)
endif()

# The ros2_control hardware on real DDS participants (docs/hardware.md): domains 210-214, one at
# a time with the process tests (the pairs share the domain numbers).
if(ROBOSYNC_WITH_FASTDDS)
  add_executable(ros2_control_test ros2_control_test.cpp)
  target_link_libraries(ros2_control_test PRIVATE robosync::ros2 GTest::gtest GTest::gtest_main robosync_warnings)
  target_include_directories(ros2_control_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  gtest_discover_tests(ros2_control_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS integration RESOURCE_LOCK dds_processes TIMEOUT 120)
endif()

# Agents driving robot processes over ros2_control's topics (docs/hardware.md): domains 215-219,
# one at a time with the other process tests.
if(ROBOSYNC_WITH_FASTDDS)
  robosync_process_test(hardware_process_test TIMEOUT 300)
endif()

# Records of real agent processes (docs/record.md): DDS domains 140-142, one at a time with the
# other process tests.
if(ROBOSYNC_WITH_FASTDDS)
  robosync_process_test(record_process_test TIMEOUT 180)
endif()

# Hosts whose clocks differ (docs/hosts.md): agents in time namespaces of their own (unshare
# --time), real processes on loopback, one at a time with the other process tests.
if(ROBOSYNC_WITH_FASTDDS)
  robosync_process_test(hosts_test TIMEOUT 180)
endif()

# Discovery servers, unicast peers, a namespace without multicast, vendor configuration from the
# environment: real launches, one at a time with the other process tests.
if(ROBOSYNC_WITH_FASTDDS AND ROBOSYNC_WITH_CYCLONEDDS)
  add_executable(discovery_test discovery_test.cpp)
  target_link_libraries(discovery_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main robosync_warnings)
  target_include_directories(discovery_test PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/deploy/include)
  target_compile_definitions(discovery_test PRIVATE
    ROBOSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROBOSYNC_BIN="$<TARGET_FILE:robosync>"
    ROBOSYNC_AGENT_BIN="$<TARGET_FILE:robosync-agent>")
  add_dependencies(discovery_test robosync robosync-agent robosync-coordinator)
  gtest_discover_tests(discovery_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS process RESOURCE_LOCK dds_processes TIMEOUT 240)
endif()

# Fast DDS and Cyclone DDS endpoints in one process: each wire type decodes identically across
# vendors. Light on CPU, but it uses real participants: one at a time with the process tests.
if(ROBOSYNC_WITH_FASTDDS AND ROBOSYNC_WITH_CYCLONEDDS)
  add_executable(cross_vendor_test cross_vendor_test.cpp)
  target_link_libraries(cross_vendor_test PRIVATE robosync::transport_dds GTest::gtest GTest::gtest_main robosync_warnings)
  gtest_discover_tests(cross_vendor_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS integration RESOURCE_LOCK dds_processes TIMEOUT 120)
endif()

# robosync latency / scale / report on tiny configurations: real processes on DDS domains 81-82,
# one at a time with the process tests. Well-formed files only; no timing is asserted.
if(ROBOSYNC_WITH_FASTDDS AND ROBOSYNC_WITH_CYCLONEDDS)
  add_executable(bench_commands_test bench_commands_test.cpp)
  target_link_libraries(bench_commands_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main
                        robosync_warnings)
  target_include_directories(bench_commands_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration)
  target_compile_definitions(bench_commands_test PRIVATE ROBOSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             ROBOSYNC_BIN="$<TARGET_FILE:robosync>")
  add_dependencies(bench_commands_test robosync robosync-agent robosync-coordinator)
  gtest_discover_tests(bench_commands_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS bench RESOURCE_LOCK dds_processes TIMEOUT 180)
endif()

# robosync as ROS 2 sees it: plain Cyclone readers/writers of the ROS 2 types (idl/ros2/)
# against real agents and coordinators whose ROS 2 endpoints are on Fast DDS (docs/ros2.md).
if(ROBOSYNC_WITH_FASTDDS AND ROBOSYNC_WITH_CYCLONEDDS)
  add_executable(ros2_wire_test ros2_wire_test.cpp)
  # urdfdom (Debian's liburdfdom-dev, ROS's URDF parser) reads the published robot_description;
  # robosync::swarm reads the swarm file the plant is compared with. Neither is on the data path.
  find_package(urdfdom REQUIRED)
  target_link_libraries(ros2_wire_test PRIVATE robosync::transport_dds robosync::swarm robosync_cyclonedds_ros2_types
                        urdfdom::urdfdom_model nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main robosync_warnings)
  target_include_directories(ros2_wire_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(ros2_wire_test PRIVATE
    ROBOSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROBOSYNC_AGENT_BIN="$<TARGET_FILE:robosync-agent>"
    ROBOSYNC_COORDINATOR_BIN="$<TARGET_FILE:robosync-coordinator>")
  add_dependencies(ros2_wire_test robosync-agent robosync-coordinator)
  gtest_discover_tests(ros2_wire_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS process RESOURCE_LOCK dds_processes TIMEOUT 180)
endif()
# The other direction: plain Fast DDS peers of the Cyclone ROS 2 endpoints. An executable of its
# own: the Fast DDS and the Cyclone generated ROS 2 headers have the same names.
if(ROBOSYNC_WITH_FASTDDS AND ROBOSYNC_WITH_CYCLONEDDS)
  add_executable(ros2_wire_fastdds_test ros2_wire_fastdds_test.cpp)
  target_link_libraries(ros2_wire_fastdds_test PRIVATE robosync::transport_dds robosync::swarm robosync_fastdds_ros2_types
                        nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main robosync_warnings)
  target_include_directories(ros2_wire_fastdds_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(ros2_wire_fastdds_test PRIVATE
    ROBOSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROBOSYNC_AGENT_BIN="$<TARGET_FILE:robosync-agent>"
    ROBOSYNC_COORDINATOR_BIN="$<TARGET_FILE:robosync-coordinator>")
  add_dependencies(ros2_wire_fastdds_test robosync-agent robosync-coordinator)
  gtest_discover_tests(ros2_wire_fastdds_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS process RESOURCE_LOCK dds_processes TIMEOUT 180)
endif()

# The impairment layer (network.apply_to_dds) on a real launch: DDS domain 190.
if(ROBOSYNC_WITH_FASTDDS)
  add_executable(impairment_test impairment_test.cpp)
  target_link_libraries(impairment_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main robosync_warnings)
  target_include_directories(impairment_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(impairment_test PRIVATE ROBOSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             ROBOSYNC_BIN="$<TARGET_FILE:robosync>")
  add_dependencies(impairment_test robosync robosync-agent robosync-coordinator)
  gtest_discover_tests(impairment_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS process RESOURCE_LOCK dds_processes TIMEOUT 180)
endif()

# DDS Security (docs/security.md): secured swarms and participants without the right
# credentials, real processes on domains 170-177, one at a time with the other process tests.
if(ROBOSYNC_WITH_FASTDDS AND ROBOSYNC_WITH_CYCLONEDDS)
  add_executable(security_test security_test.cpp)
  target_link_libraries(security_test PRIVATE robosync::swarm robosync::transport_dds nlohmann_json::nlohmann_json
                        GTest::gtest GTest::gtest_main robosync_warnings)
  target_include_directories(security_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(security_test PRIVATE
    ROBOSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROBOSYNC_BIN="$<TARGET_FILE:robosync>"
    ROBOSYNC_AGENT_BIN="$<TARGET_FILE:robosync-agent>"
    ROBOSYNC_COORDINATOR_BIN="$<TARGET_FILE:robosync-coordinator>")
  add_dependencies(security_test robosync robosync-agent robosync-coordinator)
  gtest_discover_tests(security_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS process RESOURCE_LOCK dds_processes TIMEOUT 180)
endif()

# Hostile and broken input against real agent processes (hardening_test.cpp) and the bounded
# soak under churn (soak_test.cpp): DDS domains 180-189, one at a time with the other process tests.
if(ROBOSYNC_WITH_FASTDDS)
  foreach(t hardening soak)
    add_executable(${t}_test ${t}_test.cpp)
    target_link_libraries(${t}_test PRIVATE robosync::transport_dds nlohmann_json::nlohmann_json GTest::gtest
                          GTest::gtest_main robosync_warnings)
    target_include_directories(${t}_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_compile_definitions(${t}_test PRIVATE
      ROBOSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      ROBOSYNC_BIN="$<TARGET_FILE:robosync>"
      ROBOSYNC_AGENT_BIN="$<TARGET_FILE:robosync-agent>"
      ROBOSYNC_COORDINATOR_BIN="$<TARGET_FILE:robosync-coordinator>")
    add_dependencies(${t}_test robosync robosync-agent robosync-coordinator)
  endforeach()
  gtest_discover_tests(hardening_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS process RESOURCE_LOCK dds_processes TIMEOUT 180)
  gtest_discover_tests(soak_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS soak RESOURCE_LOCK dds_processes TIMEOUT 300)
endif()
