# The servo's DDS adapter in one process over a private domain (205): test participants as the plant, the
# learner and a stranger. A DDS test, not a unit test (it takes a domain).
add_executable(servo_node_tests servo_node_test.cc)
target_link_libraries(servo_node_tests PRIVATE mrlc_servo_node mrlc_adapter_test mrlc_config GTest::gtest_main
                                               mrlc_warnings)
target_compile_definitions(servo_node_tests PRIVATE MRLC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(servo_node_tests TEST_PREFIX servo_node. PROPERTIES RUN_SERIAL TRUE TIMEOUT 60
                     ENVIRONMENT "MRLC_TEST_DOMAIN=205;MRLC_DDS_PROFILES=${MRLC_DDS_PROFILES}")
