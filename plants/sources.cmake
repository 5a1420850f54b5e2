# The module's sources, relative to this folder: read by CMakeLists.txt here and by the fuzz
# project (tests/fuzz/), so the list exists once.
set(robosync_plants_sources src/rigid_body_model.cpp src/planar_arm.cpp src/simulator.cpp)
