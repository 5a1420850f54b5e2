robosync_test(swarm_loader_test
  SOURCES swarm_loader_test.cpp plot_test.cpp
  LIBS robosync::swarm
  LABELS unit)
