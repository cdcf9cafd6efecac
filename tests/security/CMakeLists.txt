# DDS Security: the documents mrlc_keys writes (unit tests, no DDS), and a keystore made by deploy/keys tried
# with real Fast DDS participants (mrlc_security_probe), on private domains 170-175.
add_executable(security_documents_tests documents_test.cc)
target_include_directories(security_documents_tests PRIVATE "${PROJECT_SOURCE_DIR}/components/dds/include")
target_link_libraries(security_documents_tests PRIVATE mrlc_security_documents GTest::gtest_main mrlc_warnings)
target_compile_definitions(security_documents_tests PRIVATE MRLC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mrlc_unit_test(security_documents_tests TEST_PREFIX security.)

# One participant, secured by the given files or not, that writes or reads one MRLC topic.
add_executable(mrlc_security_probe probe.cc)
target_link_libraries(mrlc_security_probe PRIVATE mrlc_idl fastrtps fastcdr CLI11::CLI11 mrlc_warnings)

# deploy/keys init, then the keystore against Fast DDS 2.9.1: modes, exchange, refusals (domains 170-172).
add_test(NAME security.keystore
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/keystore_test.sh $<TARGET_FILE:mrlc_keys>
                 $<TARGET_FILE:mrlc_security_probe> ${PROJECT_SOURCE_DIR} 170)
set_tests_properties(security.keystore PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
