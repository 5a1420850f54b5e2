robosync_test(swarm_loader_test
  SOURCES swarm_loader_test.cpp task_space_test.cpp ros2_config_test.cpp limits_test.cpp fuzz_regression_test.cpp
    seed_fidelity_test.cpp clock_check_test.cpp hosts_config_test.cpp log_writer_test.cpp hardware_config_test.cpp
    desired_stream_test.cpp
  LIBS robosync::swarm nlohmann_json::nlohmann_json yaml-cpp
  LABELS unit)
