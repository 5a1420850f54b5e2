# The module's sources, relative to this folder (read here and by tests/fuzz/). The swarm file
# itself (loading, validation, building the objects it describes) is a list of its own: it is what
# the fuzz targets run.
set(robosync_swarm_file_sources src/swarm_loader.cpp src/swarm_builder.cpp)
set(robosync_swarm_sources ${robosync_swarm_file_sources} src/simulation.cpp src/run_outputs.cpp src/run_summary.cpp
  src/security.cpp src/clock_check.cpp src/log_writer.cpp src/agent_record.cpp src/thread_switches.cpp)
