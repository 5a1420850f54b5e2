# Swarms in docker containers (docs/docker.md): real images, real compose projects, docker kill,
# docker network disconnect. The image is built by a fixture, so a clean clone needs nothing by
# hand; without a Docker Engine the fixture and the tests report themselves skipped.
if(ROBOSYNC_WITH_FASTDDS)
  add_test(NAME docker_images_build
    COMMAND ${PROJECT_SOURCE_DIR}/docker/build-images.sh --build-dir ${CMAKE_BINARY_DIR} --skip-if-no-docker)
  # The first build makes the base image from Debian's packages too (minutes; docs/docker.md).
  set_tests_properties(docker_images_build PROPERTIES LABELS docker FIXTURES_SETUP docker_images SKIP_RETURN_CODE 77
    TIMEOUT 1800 RESOURCE_LOCK dds_processes)

  # The runtime .deb on a fresh bookworm container (docs/install.md): apt-get install ./robosync_*.deb
  # pulls in the runtime libraries and nothing else, and the demo swarm runs there.
  add_test(NAME Package.TheRuntimeDebInstallsOnAFreshBookwormContainerAndRunsTheDemoSwarm
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/package/deb_test.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(Package.TheRuntimeDebInstallsOnAFreshBookwormContainerAndRunsTheDemoSwarm PROPERTIES
    LABELS "docker;package" SKIP_RETURN_CODE 77 TIMEOUT 900 RESOURCE_LOCK dds_processes)

  add_executable(docker_faults_test docker_faults_test.cpp)
  target_link_libraries(docker_faults_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main robosync_warnings)
  target_include_directories(docker_faults_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration)
  target_compile_definitions(docker_faults_test PRIVATE ROBOSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             ROBOSYNC_BIN="$<TARGET_FILE:robosync>")
  add_dependencies(docker_faults_test robosync robosync-agent robosync-coordinator)
  gtest_discover_tests(docker_faults_test DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS docker RESOURCE_LOCK dds_processes TIMEOUT 300 FIXTURES_REQUIRED docker_images)
endif()
