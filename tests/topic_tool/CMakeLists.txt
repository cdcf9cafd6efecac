# mrlc_topic: its printing, filters and rate statistics (unit tests, no DDS), and end to end against the
# five real processes on a private domain (190; 191-195 are free for more cases).
add_executable(topic_tool_tests format_test.cc foxglove_protocol_test.cc)
target_link_libraries(topic_tool_tests PRIVATE mrlc_topic_format mrlc_topic_foxglove nlohmann_json::nlohmann_json yaml-cpp
                      GTest::gtest_main mrlc_warnings)
mrlc_unit_test(topic_tool_tests TEST_PREFIX topic_tool.)

add_test(NAME topic_tool.e2e
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/topic_tool_test.sh $<TARGET_FILE_DIR:mrlc_topic> ${PROJECT_SOURCE_DIR} 190)
# Five processes on a 2-core machine: alone.
set_tests_properties(topic_tool.e2e PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
