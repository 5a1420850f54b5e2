include(sources.cmake)
robosync_module(transport
  SOURCES ${robosync_transport_sources}
  PUBLIC_DEPS Eigen3::Eigen)
# SHA-256 of the ROS 2 type descriptions (ros2_type_hash.cpp).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # and the DDS Security credential checks (dds_security.cpp)
target_link_libraries(robosync_transport PRIVATE OpenSSL::Crypto)

option(ROBOSYNC_WITH_FASTDDS "Build the Fast DDS transport backend" ON)
option(ROBOSYNC_WITH_CYCLONEDDS "Build the Cyclone DDS transport backend" ON)
if(ROBOSYNC_WITH_FASTDDS)
  add_subdirectory(fastdds)
endif()
if(ROBOSYNC_WITH_CYCLONEDDS)
  add_subdirectory(cyclonedds)
endif()

# The run-time choice of backend (make_dds_agent, make_dds_coordinator and the ROS 2
# endpoints' factories, transport/dds/): whichever backends are built.
if(ROBOSYNC_WITH_FASTDDS OR ROBOSYNC_WITH_CYCLONEDDS)
  add_subdirectory(dds)
endif()
