# The swarm file (spec, loader, validation, builders), the in-process simulation, the run outputs
# and the run summary: the only code that sees YAML, so the math core never does.
include(sources.cmake)
robosync_module(swarm
  SOURCES ${robosync_swarm_sources}
  PUBLIC_DEPS robosync::agent robosync::record robosync::plants robosync::control robosync::transport robosync::plot
    nlohmann_json::nlohmann_json spdlog::spdlog
  PRIVATE_DEPS yaml-cpp fmt::fmt)
# The version a record names as its writer (docs/record.md).
target_compile_definitions(robosync_swarm PRIVATE ROBOSYNC_VERSION="${PROJECT_VERSION}")
