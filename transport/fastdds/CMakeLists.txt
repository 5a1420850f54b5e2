# Fast DDS backend. The wire types are generated from idl/ at build time, never committed.
find_package(fastrtps 2.9 REQUIRED)
find_package(fastcdr REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(idl ${PROJECT_SOURCE_DIR}/idl/robosync.idl)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(gen_sources ${gen}/robosync.cxx ${gen}/robosyncPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${gen_sources} ${gen}/robosync.h ${gen}/robosyncPubSubTypes.h
  # fastddsgen needs its output directory to exist before it runs. Its preprocessed copy of the
  # IDL goes to a temporary directory under a fixed name: /tmp by default, shared by every build
  # on the host, so two builds generating the same IDL at once overwrote each other's (seen with
  # parallel worktree builds: missing generated headers). Each run gets its own.
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen} ${gen}/tmp
  COMMAND ${FASTDDSGEN} -d ${gen} -t ${gen}/tmp -replace ${idl}
  DEPENDS ${idl}
  COMMENT "fastddsgen: generating Fast DDS types from idl/robosync.idl"
  VERBATIM)

# Generated code is not ours: no project warnings on it.
add_library(robosync_fastdds_types STATIC ${gen_sources})
target_include_directories(robosync_fastdds_types SYSTEM PUBLIC ${gen})
target_link_libraries(robosync_fastdds_types PUBLIC fastrtps fastcdr)
set_target_properties(robosync_fastdds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(robosync_transport_fastdds src/fastdds_transport.cpp)
add_library(robosync::transport_fastdds ALIAS robosync_transport_fastdds)
target_include_directories(robosync_transport_fastdds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(robosync_transport_fastdds
  PUBLIC robosync::transport
  PRIVATE robosync_fastdds_types robosync_warnings)

# The ROS 2 types (idl/ros2/), one fastddsgen run per file into gen/ros2/<package>/msg/:
# fastddsgen flattens its output, but the generated headers include each other by package path.
include(${PROJECT_SOURCE_DIR}/idl/ros2/ros2_idl.cmake)
set(ros2_gen ${CMAKE_CURRENT_BINARY_DIR}/gen/ros2)
set(ros2_sources)
foreach(type IN LISTS ROBOSYNC_ROS2_IDL)
  get_filename_component(dir ${type} DIRECTORY)
  get_filename_component(name ${type} NAME)
  set(out ${ros2_gen}/${dir})
  set(deps)
  foreach(other IN LISTS ROBOSYNC_ROS2_IDL)
    list(APPEND deps ${ROBOSYNC_ROS2_IDL_DIR}/${other}.idl)  # an include may change the output
  endforeach()
  add_custom_command(
    OUTPUT ${out}/${name}.cxx ${out}/${name}.h ${out}/${name}PubSubTypes.cxx ${out}/${name}PubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out} ${out}/tmp-${name}
    COMMAND ${FASTDDSGEN} -d ${out} -t ${out}/tmp-${name} -I ${ROBOSYNC_ROS2_IDL_DIR} -replace ${ROBOSYNC_ROS2_IDL_DIR}/${type}.idl
    DEPENDS ${deps}
    COMMENT "fastddsgen: generating Fast DDS types from idl/ros2/${type}.idl"
    VERBATIM)
  list(APPEND ros2_sources ${out}/${name}.cxx ${out}/${name}PubSubTypes.cxx)
endforeach()
add_library(robosync_fastdds_ros2_types STATIC ${ros2_sources})
target_include_directories(robosync_fastdds_ros2_types SYSTEM PUBLIC ${ros2_gen})
target_link_libraries(robosync_fastdds_ros2_types PUBLIC fastrtps fastcdr)
set_target_properties(robosync_fastdds_ros2_types PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_sources(robosync_transport_fastdds PRIVATE src/ros2_fastdds.cpp)
target_link_libraries(robosync_transport_fastdds PRIVATE robosync_fastdds_ros2_types)
