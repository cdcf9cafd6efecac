# The logger's run status (components/logger/run_status.h): its texts, without DDS.
add_executable(logger_tests run_status_test.cc)
target_include_directories(logger_tests PRIVATE "${PROJECT_SOURCE_DIR}/components/logger")
target_link_libraries(logger_tests PRIVATE GTest::gtest_main mrlc_warnings)
mrlc_unit_test(logger_tests TEST_PREFIX logger.)
# The logger's DDS adapter in one process over a private domain (208): test participants as the plant, the
# force sensor, the learner and a stranger; the run directory's files against the logger kernel's. A DDS test,
# not a unit test (it takes a domain).
add_executable(logger_node_tests logger_node_test.cc)
target_link_libraries(logger_node_tests PRIVATE mrlc_logger_node mrlc_config mrlc_core mrlc_run_files yaml-cpp
                                                GTest::gtest_main mrlc_warnings)
target_compile_definitions(logger_node_tests PRIVATE MRLC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(logger_node_tests TEST_PREFIX logger_node. PROPERTIES RUN_SERIAL TRUE TIMEOUT 60
                     ENVIRONMENT "MRLC_TEST_DOMAIN=208;MRLC_DDS_PROFILES=${MRLC_DDS_PROFILES}")
