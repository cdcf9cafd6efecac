# Interoperability: another vendor's DDS reads the samples of the running system.
# mrlc_cyclone_subscriber is built with Eclipse Cyclone DDS (C API) from the project's own idl/mrlc.idl,
# with Cyclone's idlc run at build time; the tests start it beside the five Fast DDS processes.
# Debian 12: cyclonedds-dev (library, headers, CMake package) and cyclonedds-tools (idlc);
# deploy/lib/setup.sh installs both.
enable_language(C)

find_package(CycloneDDS QUIET)
if(NOT CycloneDDS_FOUND)
  message(FATAL_ERROR "Cyclone DDS not found: the interoperability tests (tests/interop) need the Debian "
                      "package cyclonedds-dev (apt-get install cyclonedds-dev cyclonedds-tools; deploy/test "
                      "installs it), or configure with -DBUILD_TESTING=OFF")
endif()
find_program(MRLC_CYCLONE_IDLC idlc)
if(NOT MRLC_CYCLONE_IDLC)
  message(FATAL_ERROR "Cyclone DDS's IDL compiler idlc not found: install the Debian package cyclonedds-tools "
                      "(deploy/test installs it), or configure with -DBUILD_TESTING=OFF")
endif()

# C type support for every type of idl/mrlc.idl: mrlc.h / mrlc.c in this build directory.
idlc_generate(TARGET mrlc_cyclone_idl FILES "${PROJECT_SOURCE_DIR}/idl/mrlc.idl")

add_executable(mrlc_cyclone_subscriber cyclone_subscriber.c)
set_target_properties(mrlc_cyclone_subscriber PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(mrlc_cyclone_subscriber PRIVATE mrlc_cyclone_idl CycloneDDS::ddsc)
# Strict warnings for the subscriber only: the generated mrlc.c is compiled in the same target.
set_source_files_properties(cyclone_subscriber.c PROPERTIES
  COMPILE_OPTIONS "-Wall;-Wextra;-Wpedantic;-Wshadow;-Wconversion;-Wformat=2;-Werror")

# A stranger with another vendor's DDS: follows joint_state, forges servo_command (tests/e2e/intrusion_test.sh
# cyclone).
add_executable(mrlc_cyclone_forger cyclone_forger.c)
set_target_properties(mrlc_cyclone_forger PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(mrlc_cyclone_forger PRIVATE mrlc_cyclone_idl CycloneDDS::ddsc)
set_source_files_properties(cyclone_forger.c PROPERTIES
  COMPILE_OPTIONS "-Wall;-Wextra;-Wpedantic;-Wshadow;-Wconversion;-Wformat=2;-Werror")

# The five real processes over Fast DDS on private domains (196-199, apart from the other tests'), one test
# at a time: cyclone, the Cyclone subscriber beside them; tshark, a capture of their RTPS traffic (skipped,
# exit 77, when tshark is missing or cannot capture).
set(mrlc_interop_domain 196)
foreach(case cyclone tshark)
  add_test(NAME interop.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                   $<TARGET_FILE:mrlc_cyclone_subscriber> ${PROJECT_SOURCE_DIR} ${case} ${mrlc_interop_domain})
  set_tests_properties(interop.${case} PROPERTIES RUN_SERIAL TRUE TIMEOUT 300 SKIP_RETURN_CODE 77)
  math(EXPR mrlc_interop_domain "${mrlc_interop_domain} + 1")
endforeach()
