# A program of someone else's that uses an installed robosync (docs/install.md): configured
# against the install prefix only (CMAKE_PREFIX_PATH), never against the source tree. Run by
# tests/package/run.sh from ctest (label package).
cmake_minimum_required(VERSION 3.25)
project(robosync_consumer LANGUAGES CXX)

find_package(robosync 0.1 CONFIG REQUIRED)

add_executable(pd_step pd_step.cpp)
target_compile_features(pd_step PRIVATE cxx_std_20)
target_link_libraries(pd_step PRIVATE robosync::control robosync::plants)
