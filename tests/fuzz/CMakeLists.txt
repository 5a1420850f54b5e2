# libFuzzer targets, a project of its own: it must be compiled by clang (-fsanitize=fuzzer),
# while the main build uses the system compiler. The top-level build runs it as an external
# project when clang++-14 is installed (scripts/setup.sh installs it); scripts/fuzz.sh runs the
# targets on the corpus in tests/fuzz/corpus/ for a bounded time.
cmake_minimum_required(VERSION 3.25)
project(robosync_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(fastcdr REQUIRED)
find_package(ZLIB REQUIRED)

set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
# Everything the swarm loader and the agent's sample path run, instrumented for coverage and
# with ASan + UBSan, so a memory error or UB in them is a crash the fuzzer reports. Warnings are
# the gcc build's job (-Werror there); clang's own set would only add noise here.
# The main targets' own source lists (<module>/sources.cmake): the fuzz build compiles what
# they compile, never a copy of their lists. Of swarm/ only the swarm file itself.
set(fuzz_sources)
foreach(m plants control transport agent record swarm)
  include(${ROOT}/${m}/sources.cmake)
endforeach()
set(robosync_swarm_sources ${robosync_swarm_file_sources})
foreach(m plants control transport agent record swarm)
  list(TRANSFORM robosync_${m}_sources PREPEND ${ROOT}/${m}/ OUTPUT_VARIABLE sources)
  list(APPEND fuzz_sources ${sources})
endforeach()
# The parsers of the other targets' inputs: the coordinator's ROS 2 trajectory planner, and the
# credentials `security init` makes (the security files target starts from a genuine set).
list(APPEND fuzz_sources ${ROOT}/ros2/src/ros2_trajectory.cpp ${ROOT}/swarm/src/security.cpp ${ROOT}/deploy/src/security_init.cpp)
add_library(robosync_fuzz_core STATIC ${fuzz_sources})
foreach(m plants control transport agent record swarm plot ros2 deploy)
  target_include_directories(robosync_fuzz_core PUBLIC ${ROOT}/${m}/include)
endforeach()
set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
target_compile_options(robosync_fuzz_core PUBLIC ${SANITIZE} -fsanitize=fuzzer-no-link)
target_link_options(robosync_fuzz_core PUBLIC ${SANITIZE})
target_link_libraries(robosync_fuzz_core PUBLIC Eigen3::Eigen yaml-cpp fmt::fmt OpenSSL::Crypto fastcdr ZLIB::ZLIB)

foreach(target swarm_loader peer_samples ros2_trajectory security_files record)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE robosync_fuzz_core)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
