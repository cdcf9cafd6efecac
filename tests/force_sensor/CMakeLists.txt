# A recorded run's readings (components/force_sensor/recorded_readings.h): MCAP files written here with the
# project's writer, read back, and every refusal (unit tests: no participant, no DDS traffic).
add_executable(force_sensor_tests recorded_readings_test.cc)
target_link_libraries(force_sensor_tests PRIVATE mrlc_recorded_readings mrlc_idl mrlc_dds_trace mrlc_mcap
                                                 GTest::gtest_main mrlc_warnings)
mrlc_unit_test(force_sensor_tests TEST_PREFIX force_sensor.)
# The force sensor's DDS adapter in one process over a private domain (206): test participants as the plant,
# the learner and a stranger, for the configured noise chain and a replayed noise trace. A DDS test, not a
# unit test (it takes a domain).
add_executable(force_sensor_node_tests force_sensor_node_test.cc)
target_link_libraries(force_sensor_node_tests PRIVATE mrlc_force_sensor_node mrlc_recorded_readings mrlc_adapter_test
                                                      mrlc_config GTest::gtest_main mrlc_warnings)
target_compile_definitions(force_sensor_node_tests PRIVATE MRLC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(force_sensor_node_tests TEST_PREFIX force_sensor_node. PROPERTIES RUN_SERIAL TRUE TIMEOUT 60
                     ENVIRONMENT "MRLC_TEST_DOMAIN=206;MRLC_DDS_PROFILES=${MRLC_DDS_PROFILES}")
