# Runs the real `robosync` executable as a separate process, as a user would.
robosync_test(sim_cli_test
  SOURCES sim_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(sim_cli_test PRIVATE ROBOSYNC_BIN="$<TARGET_FILE:robosync>")
add_dependencies(sim_cli_test robosync)
