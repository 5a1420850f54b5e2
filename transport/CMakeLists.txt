robosync_module(transport
  SOURCES src/messages.cpp src/link_model.cpp src/sim_transport.cpp src/impaired_transport.cpp src/dds.cpp src/dds_security.cpp src/ros2_names.cpp src/ros2_type_hash.cpp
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

# The run-time choice of backend (make_dds_agent / make_dds_coordinator): whichever are built.
if(ROBOSYNC_WITH_FASTDDS OR ROBOSYNC_WITH_CYCLONEDDS)
  add_library(robosync_transport_dds src/dds_factory.cpp src/ros2_factory.cpp)
  add_library(robosync::transport_dds ALIAS robosync_transport_dds)
  target_link_libraries(robosync_transport_dds PUBLIC robosync::transport PRIVATE robosync_warnings)
  if(ROBOSYNC_WITH_FASTDDS)
    target_link_libraries(robosync_transport_dds PUBLIC robosync::transport_fastdds)
    target_compile_definitions(robosync_transport_dds PRIVATE ROBOSYNC_HAVE_FASTDDS)
  endif()
  if(ROBOSYNC_WITH_CYCLONEDDS)
    target_link_libraries(robosync_transport_dds PUBLIC robosync::transport_cyclonedds)
    target_compile_definitions(robosync_transport_dds PRIVATE ROBOSYNC_HAVE_CYCLONEDDS)
  endif()
endif()
