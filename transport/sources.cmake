# The interface module's sources, relative to this folder (read here and by tests/fuzz/): no
# vendor in them; the backends and the factory that chooses one are in fastdds/, cyclonedds/, dds/.
set(robosync_transport_sources src/messages.cpp src/link_model.cpp src/sim_transport.cpp src/impaired_transport.cpp
  src/dds.cpp src/dds_security.cpp src/ros2_names.cpp src/ros2_type_hash.cpp src/clock_exchange.cpp)
