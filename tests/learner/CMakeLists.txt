# The learner's DDS adapter in one process over a private domain (207): its run() in a thread, test
# participants as the plant, the servo, the force sensor, the logger and a stranger. A DDS test, not a unit
# test (it takes a domain).
add_executable(learner_node_tests learner_node_test.cc)
target_link_libraries(learner_node_tests PRIVATE mrlc_learner_node mrlc_adapter_test mrlc_run_files mrlc_config
                                                 GTest::gtest_main mrlc_warnings)
target_compile_definitions(learner_node_tests PRIVATE MRLC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(learner_node_tests TEST_PREFIX learner_node. PROPERTIES RUN_SERIAL TRUE TIMEOUT 60
                     ENVIRONMENT "MRLC_TEST_DOMAIN=207;MRLC_DDS_PROFILES=${MRLC_DDS_PROFILES}")
