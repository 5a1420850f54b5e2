# The module's sources, relative to this folder (read here and by tests/fuzz/).
set(robosync_agent_sources src/agent.cpp src/hardware.cpp src/realtime.cpp src/sample_check.cpp src/swarm_clock.cpp)
