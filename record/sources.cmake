# The module's sources, relative to this folder (read here and by tests/fuzz/).
set(robosync_record_sources src/codec.cpp src/recorder.cpp src/record_reader.cpp src/replay_transport.cpp)
