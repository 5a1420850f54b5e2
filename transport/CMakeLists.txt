robosync_module(transport
  SOURCES src/messages.cpp src/sim_transport.cpp
  PUBLIC_DEPS Eigen3::Eigen)

option(ROBOSYNC_WITH_FASTDDS "Build the Fast DDS transport backend" ON)
if(ROBOSYNC_WITH_FASTDDS)
  add_subdirectory(fastdds)
endif()
