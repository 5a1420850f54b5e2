include(GoogleTest)

# robosync_test(<name> SOURCES ... LIBS ... [LABELS ...])
function(robosync_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main robosync_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "ROBOSYNC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_subdirectory(unit/plants)
add_subdirectory(unit/control)
add_subdirectory(unit/transport)
add_subdirectory(unit/agent)
add_subdirectory(unit/cli)
add_subdirectory(integration)
