# The layout rule (docs/architecture.md): one concept per folder, dependencies only downward.
# Each row is a unit, the folders (or files) that are it, and the units it may use directly;
# what those may use it may use too. A unit's folders (or files) are matched longest first.
#
# Held in two ways, both from this one table:
# - robosync_check_layout_links(): at configure time, every target of a unit may link robosync
#   targets of its own unit or of the units it may use; anything else fails the configure.
#   -DROBOSYNC_LAYOUT_VERBOSE=ON lists what each target links.
# - cmake -DROBOSYNC_ROOT=<source dir> -P cmake/robosync_layout.cmake: every #include
#   "robosync/..." of a unit's files names a header of its own unit or of one it may use (run at
#   configure time and by the test Layout.NoFolderIncludesAHeaderOfAFolderAboveIt).
if(CMAKE_SCRIPT_MODE_FILE)
  cmake_policy(VERSION 3.25)
endif()
set(ROBOSYNC_LAYOUT
  "plants|plants|"
  "control|control|plants"
  "transport|transport|"
  "transport_fastdds|transport/fastdds|transport"
  "transport_cyclonedds|transport/cyclonedds|transport"
  "transport_dds|transport/dds|transport_fastdds transport_cyclonedds"
  "agent|agent|control transport"
  "record|record|agent"
  "plot|plot|"
  "swarm|swarm|agent plot record"
  "ros2|ros2|swarm transport_dds"
  "robosync-agent|processes/agent_main.cpp|swarm ros2 transport_dds"
  "robosync-coordinator|processes/coordinator_main.cpp|swarm ros2 transport_dds"
  "robosync-robot|processes/robot_main.cpp|swarm transport_dds"
  "deploy|deploy|swarm"
  "lab|lab|deploy transport_dds"
  "robosync|cli|lab deploy swarm ros2")
# Targets that are part of a unit without carrying its name: generated wire types, the lab's
# per-vendor latency paths.
set(ROBOSYNC_LAYOUT_PARTS
  "fastdds_types=transport_fastdds" "fastdds_ros2_types=transport_fastdds"
  "cyclonedds_types=transport_cyclonedds" "cyclonedds_ros2_types=transport_cyclonedds"
  "lab_latency_fastdds=lab" "lab_latency_cyclonedds=lab")

function(_robosync_layout_row unit out_folders out_deps)
  foreach(row IN LISTS ROBOSYNC_LAYOUT)
    string(REPLACE "|" ";" f "${row}")
    list(GET f 0 u)
    if(u STREQUAL unit)
      list(GET f 1 folders)
      list(GET f 2 deps)
      string(REPLACE " " ";" folders "${folders}")
      string(REPLACE " " ";" deps "${deps}")
      set(${out_folders} "${folders}" PARENT_SCOPE)
      set(${out_deps} "${deps}" PARENT_SCOPE)
      return()
    endif()
  endforeach()
  message(FATAL_ERROR "layout: no unit ${unit} in cmake/robosync_layout.cmake")
endfunction()

function(_robosync_layout_units out)
  set(units)
  foreach(row IN LISTS ROBOSYNC_LAYOUT)
    string(REPLACE "|" ";" f "${row}")
    list(GET f 0 u)
    list(APPEND units ${u})
  endforeach()
  set(${out} "${units}" PARENT_SCOPE)
endfunction()

# Every unit `unit` may use: its direct ones and, recursively, theirs.
function(_robosync_layout_allowed unit out)
  set(todo ${unit})
  set(seen)
  while(todo)
    list(POP_FRONT todo u)
    _robosync_layout_row(${u} folders deps)
    foreach(d IN LISTS deps)
      if(NOT d IN_LIST seen)
        list(APPEND seen ${d})
        list(APPEND todo ${d})
      endif()
    endforeach()
  endwhile()
  set(${out} "${seen}" PARENT_SCOPE)
endfunction()

# The unit of a robosync target name (robosync_x, robosync::x, an executable); empty for a
# target that is not robosync's, "-" for the warnings target.
function(_robosync_layout_unit_of target out)
  _robosync_layout_units(units)
  string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" target "${target}")
  if(target STREQUAL "robosync_warnings")
    set(${out} "-" PARENT_SCOPE)
    return()
  endif()
  if(target IN_LIST units)
    set(${out} ${target} PARENT_SCOPE)
    return()
  endif()
  if(NOT target MATCHES "^robosync(_|::)(.*)$")
    set(${out} "" PARENT_SCOPE)
    return()
  endif()
  set(name ${CMAKE_MATCH_2})
  if(name IN_LIST units)
    set(${out} ${name} PARENT_SCOPE)
    return()
  endif()
  foreach(p IN LISTS ROBOSYNC_LAYOUT_PARTS)
    string(REPLACE "=" ";" kv "${p}")
    list(GET kv 0 k)
    list(GET kv 1 v)
    if(k STREQUAL name)
      set(${out} ${v} PARENT_SCOPE)
      return()
    endif()
  endforeach()
  message(FATAL_ERROR "layout: target ${target} belongs to no unit: add it to ROBOSYNC_LAYOUT or ROBOSYNC_LAYOUT_PARTS "
                      "in cmake/robosync_layout.cmake")
endfunction()

# Configure time, after every target exists.
function(robosync_check_layout_links)
  _robosync_layout_units(units)
  set(targets)
  foreach(u IN LISTS units)
    foreach(t robosync_${u} ${u})
      if(TARGET ${t})
        list(APPEND targets ${t})
      endif()
    endforeach()
  endforeach()
  foreach(p IN LISTS ROBOSYNC_LAYOUT_PARTS)
    string(REPLACE "=" ";" kv "${p}")
    list(GET kv 0 k)
    if(TARGET robosync_${k})
      list(APPEND targets robosync_${k})
    endif()
  endforeach()
  set(bad)
  set(report)
  foreach(t IN LISTS targets)
    _robosync_layout_unit_of(${t} unit)
    _robosync_layout_allowed(${unit} allowed)
    string(REPLACE ";" ", " allowed_text "${allowed}")
    get_target_property(direct ${t} LINK_LIBRARIES)
    get_target_property(iface ${t} INTERFACE_LINK_LIBRARIES)
    set(linked)
    foreach(d IN LISTS direct iface)
      if(NOT d OR d MATCHES "-NOTFOUND$")
        continue()
      endif()
      _robosync_layout_unit_of("${d}" du)
      if(du STREQUAL "" OR du STREQUAL "-")
        continue()
      endif()
      list(APPEND linked ${du})
      if(NOT du STREQUAL unit AND NOT du IN_LIST allowed)
        list(APPEND bad "${t} (${unit}) links ${d} (${du}); ${unit} may use: ${allowed_text}")
      endif()
    endforeach()
    list(REMOVE_DUPLICATES linked)
    list(REMOVE_ITEM linked ${unit})
    string(REPLACE ";" ", " linked "${linked}")
    list(APPEND report "  ${t}: ${linked}")
  endforeach()
  if(bad)
    string(REPLACE ";" "\n  " bad "${bad}")
    message(FATAL_ERROR "layout: a target links what its folder may not use (cmake/robosync_layout.cmake):\n  ${bad}")
  endif()
  list(LENGTH targets n)
  message(STATUS "layout: ${n} targets link only downward")
  if(ROBOSYNC_LAYOUT_VERBOSE)
    foreach(line IN LISTS report)
      message(STATUS "layout: ${line}")
    endforeach()
  endif()
endfunction()

# The unit a source file belongs to: the longest folder (or file) of the table that holds it.
function(_robosync_layout_file_unit rel out)
  set(best "")
  set(best_len 0)
  foreach(row IN LISTS ROBOSYNC_LAYOUT)
    string(REPLACE "|" ";" f "${row}")
    list(GET f 0 u)
    list(GET f 1 folders)
    string(REPLACE " " ";" folders "${folders}")
    foreach(folder IN LISTS folders)
      string(LENGTH "${folder}" len)
      if((rel STREQUAL folder OR rel MATCHES "^${folder}/") AND len GREATER best_len)
        set(best ${u})
        set(best_len ${len})
      endif()
    endforeach()
  endforeach()
  set(${out} "${best}" PARENT_SCOPE)
endfunction()

# Every robosync header an include names, by the unit whose include/ folder holds it.
function(robosync_check_layout_includes root)
  _robosync_layout_units(units)
  set(bad)
  set(checked 0)
  foreach(u IN LISTS units)
    _robosync_layout_row(${u} folders deps)
    _robosync_layout_allowed(${u} allowed)
    string(REPLACE ";" ", " allowed_text "${allowed}")
    foreach(folder IN LISTS folders)
      if(IS_DIRECTORY ${root}/${folder})
        file(GLOB_RECURSE files RELATIVE ${root} ${root}/${folder}/*.cpp ${root}/${folder}/*.hpp ${root}/${folder}/*.h)
      else()
        set(files ${folder})
      endif()
      foreach(rel IN LISTS files)
        _robosync_layout_file_unit(${rel} owner)
        if(NOT owner STREQUAL u)
          continue()
        endif()
        math(EXPR checked "${checked} + 1")
        file(STRINGS ${root}/${rel} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]robosync/")
        foreach(line IN LISTS lines)
          string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[\"<]([^\">]+)[\">].*$" "\\1" header "${line}")
          foreach(hu IN LISTS units)
            _robosync_layout_row(${hu} hfolders hdeps)
            foreach(hf IN LISTS hfolders)
              if(EXISTS ${root}/${hf}/include/${header})
                if(NOT hu STREQUAL u AND NOT hu IN_LIST allowed)
                  list(APPEND bad "${rel} (${u}) includes ${header} (${hu}); ${u} may use: ${allowed_text}")
                endif()
              endif()
            endforeach()
          endforeach()
        endforeach()
      endforeach()
    endforeach()
  endforeach()
  if(bad)
    string(REPLACE ";" "\n  " bad "${bad}")
    message(FATAL_ERROR "layout: a file includes a header its folder may not use (cmake/robosync_layout.cmake):\n  ${bad}")
  endif()
  message(STATUS "layout: the includes of ${checked} files point only downward")
endfunction()

if(CMAKE_SCRIPT_MODE_FILE AND ROBOSYNC_ROOT)
  robosync_check_layout_includes(${ROBOSYNC_ROOT})
endif()
