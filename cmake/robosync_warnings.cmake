# One interface target carries the warning flags, so every module opts in the same way
# (ruckig style) and CI can turn them into errors with a single option.
add_library(robosync_warnings INTERFACE)
target_compile_options(robosync_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Woverloaded-virtual -Wnull-dereference)
if(ROBOSYNC_WERROR)
  target_compile_options(robosync_warnings INTERFACE -Werror)
endif()

# Helper: a module library with public headers under <module>/include.
function(robosync_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(robosync_${name} ${ARG_SOURCES})
  add_library(robosync::${name} ALIAS robosync_${name})
  target_include_directories(robosync_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  # The warnings are this build's, not an installed target's usage requirement.
  target_link_libraries(robosync_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE $<BUILD_INTERFACE:robosync_warnings> ${ARG_PRIVATE_DEPS})
endfunction()
