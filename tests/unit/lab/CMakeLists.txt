robosync_test(lab_test
  SOURCES redundant_nullspace_test.cpp scara_deadband_test.cpp
  LIBS robosync::lab nlohmann_json::nlohmann_json
  LABELS unit)
