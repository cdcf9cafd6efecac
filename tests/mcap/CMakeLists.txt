# The MCAP writer and reader (components/mcap): the specification's record layout field by field, a whole
# file's structure, every compression (unit tests, no DDS).
add_executable(mcap_tests mcap_test.cc)
target_link_libraries(mcap_tests PRIVATE mrlc_mcap GTest::gtest_main mrlc_warnings)
if(COMMAND mrlc_unit_test)  # the unit-test set that deploy/test also runs under the sanitizers
  mrlc_unit_test(mcap_tests TEST_PREFIX mcap.)
else()
  gtest_discover_tests(mcap_tests TEST_PREFIX mcap.)
endif()

# A foreign writer: Cyclone DDS with a type of its own (foreign.idl), for the recording test below.
enable_language(C)
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET mrlc_mcap_foreign_idl FILES "${CMAKE_CURRENT_SOURCE_DIR}/foreign.idl")
add_executable(mrlc_cyclone_foreign_writer cyclone_foreign_writer.c)
set_target_properties(mrlc_cyclone_foreign_writer PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_link_libraries(mrlc_cyclone_foreign_writer PRIVATE mrlc_mcap_foreign_idl CycloneDDS::ddsc)
