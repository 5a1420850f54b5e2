# The factory that knows both backends: the one place that names a vendor's backend, so the
# interface (transport/) depends on none.
robosync_module(transport_dds
  SOURCES src/dds_factory.cpp src/ros2_factory.cpp
  PUBLIC_DEPS robosync::transport)
if(ROBOSYNC_WITH_FASTDDS)
  target_link_libraries(robosync_transport_dds PUBLIC robosync::transport_fastdds)
  target_compile_definitions(robosync_transport_dds PRIVATE ROBOSYNC_HAVE_FASTDDS)
endif()
if(ROBOSYNC_WITH_CYCLONEDDS)
  target_link_libraries(robosync_transport_dds PUBLIC robosync::transport_cyclonedds)
  target_compile_definitions(robosync_transport_dds PRIVATE ROBOSYNC_HAVE_CYCLONEDDS)
endif()
