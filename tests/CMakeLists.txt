include(GoogleTest)

# robosync_test(<name> SOURCES ... LIBS ... [LABELS ...])
function(robosync_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main robosync_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE ROBOSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

# The layout rule on the files as they are now (the configure checked them when it ran).
add_test(NAME Layout.NoFolderIncludesAHeaderOfAFolderAboveIt
  COMMAND ${CMAKE_COMMAND} -DROBOSYNC_ROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/robosync_layout.cmake)
set_tests_properties(Layout.NoFolderIncludesAHeaderOfAFolderAboveIt PROPERTIES LABELS unit)

add_subdirectory(unit/plants)
add_subdirectory(unit/control)
if(NOT ROBOSYNC_CORE_ONLY)
  add_subdirectory(unit/transport)
  add_subdirectory(unit/agent)
  add_subdirectory(unit/record)
  add_subdirectory(unit/plot)
  add_subdirectory(unit/swarm)
  add_subdirectory(unit/ros2)
  add_subdirectory(unit/deploy)
  add_subdirectory(unit/lab)
  add_subdirectory(integration)
  add_subdirectory(docker)
endif()

# An installed robosync as another project uses it (tests/package/): cmake --install into a
# temporary prefix, find_package(robosync) there, a PD+ step through the imported targets.
add_test(NAME Package.AnInstalledRobosyncIsFoundByFindPackageAndRunsAPdPlusStep
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/package/run.sh ${CMAKE_BINARY_DIR})
# The lock: it compiles, and a process test's 500 Hz loops beside it would test the machine's load
# rather than robosync; it runs while the unit tests do (they take no lock).
set_tests_properties(Package.AnInstalledRobosyncIsFoundByFindPackageAndRunsAPdPlusStep PROPERTIES LABELS package TIMEOUT 300
  RESOURCE_LOCK dds_processes)

# libFuzzer targets (tests/fuzz/): a clang-built project of their own (libFuzzer needs clang),
# built with the rest and run for a bounded time by scripts/fuzz.sh as one test (label fuzz).
option(ROBOSYNC_FUZZ "Build the libFuzzer targets (needs clang++-14 and libclang-rt-14-dev)" ON)
find_program(ROBOSYNC_CLANGXX NAMES clang++-14)
if(ROBOSYNC_FUZZ AND ROBOSYNC_CLANGXX AND NOT ROBOSYNC_CORE_ONLY)
  include(ExternalProject)
  ExternalProject_Add(robosync_fuzzers
    SOURCE_DIR ${PROJECT_SOURCE_DIR}/tests/fuzz
    BINARY_DIR ${CMAKE_BINARY_DIR}/fuzz
    CMAKE_ARGS -DCMAKE_CXX_COMPILER=${ROBOSYNC_CLANGXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo
    CMAKE_GENERATOR ${CMAKE_GENERATOR}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON)  # its sources are the main tree's: let its own build decide what changed
  # Every target (swarm file, peer samples, ROS 2 trajectory, security files, agent records), 12 s each: a smoke
  # run on every change; the campaign at depth is docs/hardening.md's.
  add_test(NAME Fuzz.EveryTargetSurvivesABoundedRun
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh --build-dir ${CMAKE_BINARY_DIR}/fuzz --seconds 12)
  # A core busy for a minute: like the package test, never beside the process tests.
  set_tests_properties(Fuzz.EveryTargetSurvivesABoundedRun PROPERTIES LABELS fuzz TIMEOUT 300 RESOURCE_LOCK dds_processes)
elseif(ROBOSYNC_FUZZ AND NOT ROBOSYNC_CORE_ONLY)
  message(STATUS "robosync: clang++-14 not found: no fuzz targets (scripts/setup.sh installs clang-14)")
endif()
