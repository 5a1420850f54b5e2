# Fast DDS backend. The wire types are generated from idl/ at build time, never committed.
find_package(fastrtps 2.9 REQUIRED)
find_package(fastcdr REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(idl ${PROJECT_SOURCE_DIR}/idl/robosync.idl)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(gen_sources ${gen}/robosync.cxx ${gen}/robosyncPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${gen_sources} ${gen}/robosync.h ${gen}/robosyncPubSubTypes.h
  # fastddsgen needs its output directory to exist before it runs.
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
  COMMAND ${FASTDDSGEN} -d ${gen} -replace ${idl}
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
