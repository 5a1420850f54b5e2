robosync_test(plot_test
  SOURCES plot_test.cpp
  LIBS robosync::plot
  LABELS unit)
