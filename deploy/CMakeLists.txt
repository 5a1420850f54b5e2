# Running a swarm's processes: launch (spawning, supervision, Ctrl-C), compose files and runs,
# Fast DDS discovery servers, `security init`.
robosync_module(deploy
  SOURCES src/spawn.cpp src/launch.cpp src/compose.cpp src/compose_run.cpp src/discovery_servers.cpp src/security_init.cpp
  PUBLIC_DEPS robosync::swarm robosync::transport
  PRIVATE_DEPS fmt::fmt spdlog::spdlog yaml-cpp)
# `robosync security init` makes keys, certificates and S/MIME documents with libcrypto.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(robosync_deploy PRIVATE OpenSSL::Crypto)
