# The MCAP writer and reader (components/mcap): the specification's record layout field by field, a whole
# file's structure, every compression (unit tests, no DDS).
add_executable(mcap_tests mcap_test.cc)
target_link_libraries(mcap_tests PRIVATE mrlc_mcap GTest::gtest_main mrlc_warnings)
if(COMMAND mrlc_unit_test)  # the unit-test set that deploy/test also runs under the sanitizers
  mrlc_unit_test(mcap_tests TEST_PREFIX mcap.)
else()
  gtest_discover_tests(mcap_tests TEST_PREFIX mcap.)
endif()
