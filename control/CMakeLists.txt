include(sources.cmake)
robosync_module(control
  SOURCES ${robosync_control_sources}
  PUBLIC_DEPS Eigen3::Eigen robosync::plants)
