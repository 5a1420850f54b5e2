# Figures: gnuplot scripts rendered to PNG. Below swarm/ because every run writes errors.png;
# the lab's figures use it too. Knows nothing of robosync.
robosync_module(plot
  SOURCES src/plot.cpp
  PRIVATE_DEPS fmt::fmt)
