# The Debian package mrlc_<version>_amd64.deb (deploy/package; `cpack -G DEB` in a build tree): the install
# rules and the CPack settings, in this one place, over targets defined in the components' CMakeLists.
#
#   /usr/bin/                the programs the deployments run, the tools and the benchmarks
#   /usr/share/mrlc/         idl/mrlc.idl, config/ (the robot, scenarios/, baselines/, timing/, dds_profiles.xml),
#                            deploy/local.yaml and deploy/examples/: the checkout's relative paths, which the
#                            programs look up beside themselves (<bin>/../share/mrlc, mrlc/data_files.h)
#   /usr/share/doc/mrlc/     copyright, changelog.gz (Debian policy)
include(GNUInstallDirs)

# Debian policy modes, whatever the umask of the machine that builds the package.
set(CMAKE_INSTALL_DEFAULT_DIRECTORY_PERMISSIONS
    OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)

set(mrlc_packaged_programs
  mrlc_launch mrlc_plant mrlc_servo mrlc_force_sensor mrlc_force_replay mrlc_learner mrlc_logger
  mrlc_inprocess mrlc_discovery_server mrlc_topic mrlc_keys
  mrlc_bench_inprocess mrlc_bench_law mrlc_bench_engines dds_pingpong)
install(TARGETS ${mrlc_packaged_programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# deploy/package builds only what the package holds.
add_custom_target(mrlc_package_programs DEPENDS ${mrlc_packaged_programs})

set(mrlc_data_dir ${CMAKE_INSTALL_DATADIR}/mrlc)
install(FILES ${PROJECT_SOURCE_DIR}/idl/mrlc.idl DESTINATION ${mrlc_data_dir}/idl)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${mrlc_data_dir}/config
        FILES_MATCHING PATTERN "*.yaml" PATTERN "*.xml")
install(FILES ${PROJECT_SOURCE_DIR}/deploy/local.yaml DESTINATION ${mrlc_data_dir}/deploy)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/examples/ DESTINATION ${mrlc_data_dir}/deploy/examples)

# Who answers for the package (control's Maintainer, the changelog's trailer): a placeholder address of the
# documentation domain until a lab sets its own (-DMRLC_PACKAGE_MAINTAINER="Name <address>").
set(MRLC_PACKAGE_MAINTAINER "MRLC maintainers <mrlc@example.org>" CACHE STRING "Maintainer of the Debian package")

# copyright and the Debian changelog (gzip -9n: no name, no time stamp, as lintian wants), at configure time.
set(mrlc_doc_dir ${CMAKE_INSTALL_DATAROOTDIR}/doc/${PROJECT_NAME})
configure_file(changelog.in ${CMAKE_CURRENT_BINARY_DIR}/changelog @ONLY)
find_program(MRLC_GZIP gzip REQUIRED)
execute_process(COMMAND ${MRLC_GZIP} -9nc ${CMAKE_CURRENT_BINARY_DIR}/changelog
                OUTPUT_FILE ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz COMMAND_ERROR_IS_FATAL ANY)
install(FILES copyright ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz DESTINATION ${mrlc_doc_dir})

# CPack: one DEB; Depends from dpkg-shlibdeps over the programs (Fast DDS, yaml-cpp, spdlog, MuJoCo, zstd,
# lz4, zlib, libstdc++, ...). What the launcher and the keystore script run, only on some deployments: ip
# (netns hosts), ssh (ssh hosts), openssl (deploy/keys' keys and signatures): Recommends.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ${PROJECT_NAME})
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "The MRLC project")
set(CPACK_PACKAGE_CONTACT "${MRLC_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "model reference learning control of a SCARA arm over Fast DDS")
# The extended description; CPack puts the summary above it.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "Discrete-time Model Reference Learning Control (MRLC) for a three-joint SCARA\n"
    "arm in contact with a surface: the plant, servo, force sensor, learner and\n"
    "logger run as separate processes over Fast DDS, started and supervised by\n"
    "mrlc_launch from a deployment file; mrlc_inprocess runs the same experiment in\n"
    "one process. Includes the robot configuration, the QoS profiles, the IDL, the\n"
    "example deployments, mrlc_topic (inspection, recording, Foxglove) and\n"
    "mrlc_keys (DDS Security documents).")
string(REPLACE ";" "" CPACK_DEBIAN_PACKAGE_DESCRIPTION "${CPACK_DEBIAN_PACKAGE_DESCRIPTION}")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # mrlc_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "iproute2, openssh-client, openssl")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_SOURCE_GENERATOR "")
include(CPack)
