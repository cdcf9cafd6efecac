# The plant's DDS adapter in one process over a private domain (173): test participants as the learner, the
# servo and a stranger. A DDS test, not a unit test (it takes a domain).
add_executable(plant_node_tests plant_node_test.cc)
target_link_libraries(plant_node_tests PRIVATE mrlc_plant_node mrlc_adapter_test mrlc_config GTest::gtest_main mrlc_warnings)
target_compile_definitions(plant_node_tests PRIVATE MRLC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(plant_node_tests TEST_PREFIX plant_node. PROPERTIES RUN_SERIAL TRUE TIMEOUT 60
                     ENVIRONMENT "MRLC_TEST_DOMAIN=173;MRLC_DDS_PROFILES=${MRLC_DDS_PROFILES}")
