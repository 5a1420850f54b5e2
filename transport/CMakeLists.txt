robosync_module(transport
  SOURCES src/messages.cpp src/sim_transport.cpp
  PUBLIC_DEPS Eigen3::Eigen)
