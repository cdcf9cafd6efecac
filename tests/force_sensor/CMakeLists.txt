# A recorded run's readings (components/force_sensor/recorded_readings.h): MCAP files written here with the
# project's writer, read back, and every refusal (unit tests: no participant, no DDS traffic).
add_executable(force_sensor_tests recorded_readings_test.cc)
target_link_libraries(force_sensor_tests PRIVATE mrlc_recorded_readings mrlc_idl mrlc_dds_trace mrlc_mcap
                                                 GTest::gtest_main mrlc_warnings)
mrlc_unit_test(force_sensor_tests TEST_PREFIX force_sensor.)
