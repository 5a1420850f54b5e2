# The agent record (docs/record.md): what one agent's step consumed, its format (Fast CDR frames
# with a CRC each), the recorder that captures it between the step and its clock and transport,
# the reader, and the transport and clock that hand it back in a replay.
include(sources.cmake)
find_package(fastcdr REQUIRED)
find_package(ZLIB REQUIRED)
robosync_module(record
  SOURCES ${robosync_record_sources}
  PUBLIC_DEPS robosync::agent
  PRIVATE_DEPS fastcdr ZLIB::ZLIB)
