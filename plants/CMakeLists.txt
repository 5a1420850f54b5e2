robosync_module(plants
  SOURCES src/rigid_body_model.cpp src/planar_arm.cpp src/simulator.cpp
  PUBLIC_DEPS Eigen3::Eigen)
