# What `cmake --install` puts where (docs/install.md), and the Debian packages CPack makes of it.
#
# Two components, one per package:
#   runtime  robosync, robosync-agent, robosync-coordinator, robosync-robot and the example swarm files
#            (share/robosync/config): what a robot host needs.
#   dev      the public libraries (static), their headers and the CMake package: what a program
#            linking robosync's control or plant code needs.
# The libraries a program may link are the math core, the transport interface and the Agent step
# (robosync::plants, ::control, ::transport, ::agent); the rest (the swarm file, deployment, the
# lab, the vendors' backends) are the executables' insides and stay uninstalled.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(ROBOSYNC_PUBLIC_MODULES plants control transport agent)
foreach(module IN LISTS ROBOSYNC_PUBLIC_MODULES)
  if(NOT TARGET robosync_${module})
    continue()
  endif()
  set_target_properties(robosync_${module} PROPERTIES EXPORT_NAME ${module})
  target_include_directories(robosync_${module} PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(TARGETS robosync_${module} EXPORT robosyncTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${module}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
endforeach()

set(ROBOSYNC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/robosync)
install(EXPORT robosyncTargets NAMESPACE robosync:: DESTINATION ${ROBOSYNC_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/robosyncConfig.cmake.in
  ${PROJECT_BINARY_DIR}/robosyncConfig.cmake INSTALL_DESTINATION ${ROBOSYNC_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/robosyncConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/robosyncConfig.cmake ${PROJECT_BINARY_DIR}/robosyncConfigVersion.cmake
  DESTINATION ${ROBOSYNC_CMAKE_DIR} COMPONENT dev)

foreach(exe robosync robosync-agent robosync-coordinator robosync-robot)
  if(TARGET ${exe})
    install(TARGETS ${exe} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
  endif()
endforeach()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/robosync/config COMPONENT runtime
  FILES_MATCHING PATTERN "*.yaml")

# Debian packages (scripts/package.sh): robosync (runtime) and robosync-dev.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME robosync)
set(CPACK_PACKAGE_VENDOR "robosync")
set(CPACK_PACKAGE_CONTACT "robosync maintainers <robosync@localhost>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Distributed multi-robot synchronization over DDS")
set(CPACK_PACKAGE_INSTALL_DIRECTORY /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)  # debug info is most of a RelWithDebInfo build's size
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # robosync_0.1.0_amd64.deb, robosync-dev_0.1.0_amd64.deb
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME robosync)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION "Distributed multi-robot synchronization over DDS
 robosync-agent drives one manipulator's coupled synchronization controller and talks to its
 peers over DDS (Fast DDS or Cyclone DDS); robosync-coordinator starts and watches a swarm;
 robosync launches, simulates and measures swarms.")
# The runtime package's dependencies are the Debian packages its executables' shared libraries
# come from (dpkg-shlibdeps), and gnuplot for the plots of `robosync sim` and `launch`.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "gnuplot-nox")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME robosync-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_DESCRIPTION "Distributed multi-robot synchronization over DDS: development files
 The static libraries robosync::plants, robosync::control, robosync::transport and
 robosync::agent, their headers and the CMake package (find_package(robosync CONFIG)).")
# What the CMake package's imported targets need at a consumer's build (robosyncConfig.cmake).
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libeigen3-dev (>= 3.4), libssl-dev")
include(CPack)
