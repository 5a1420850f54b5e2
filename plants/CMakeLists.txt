include(sources.cmake)
robosync_module(plants
  SOURCES ${robosync_plants_sources}
  PUBLIC_DEPS Eigen3::Eigen)
