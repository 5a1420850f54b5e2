cmake_minimum_required(VERSION 3.25)
project(robosync VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every executable in one folder, so `robosync launch` finds robosync-agent and
# robosync-coordinator next to itself.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ROBOSYNC_WERROR "Treat compiler warnings as errors" OFF)
option(ROBOSYNC_BUILD_TESTS "Build the test suite" ON)
option(ROBOSYNC_BUILD_BENCH "Build the benchmarks" ON)
# Only the middleware-free math core (plants, control): for fast iteration on the kernels.
option(ROBOSYNC_CORE_ONLY "Build only plants and control" OFF)

include(cmake/robosync_warnings.cmake)
include(cmake/robosync_layout.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

add_subdirectory(plants)
add_subdirectory(control)
if(NOT ROBOSYNC_CORE_ONLY)
  add_subdirectory(transport)
  add_subdirectory(agent)
  add_subdirectory(record)
  add_subdirectory(plot)
  add_subdirectory(swarm)
  add_subdirectory(ros2)
  add_subdirectory(deploy)
  add_subdirectory(lab)
  add_subdirectory(processes)
  add_subdirectory(cli)
endif()
# cmake --install, find_package(robosync), and the Debian packages (docs/install.md).
include(cmake/robosync_install.cmake)

if(ROBOSYNC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ROBOSYNC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Dependencies only point down (cmake/robosync_layout.cmake): what every target links, and what
# every file includes.
robosync_check_layout_links()
robosync_check_layout_includes(${PROJECT_SOURCE_DIR})
