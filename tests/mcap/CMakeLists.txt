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

# End to end, with Foxglove's readers under Node (npm packages from package-lock.json, node_setup.sh; exit 77
# only when npm cannot reach its registry): a foreign Cyclone writer recorded (domain 230); a 5-trial run
# recorded, checked against steps.csv and played back (domain 231). The run holds trial 0 until the
# recorder has matched every writer (recording_gate.sh): without, the recorder joined late, 0 samples of
# plant_trace in about 1 run of 3 under load. 10 of 10 passed at a load average of 5-7.
set(mrlc_mcap_domain 230)
foreach(case foreign run)
  add_test(NAME mcap.recording.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/recording_test.sh $<TARGET_FILE_DIR:mrlc_topic> ${PROJECT_SOURCE_DIR}
                   ${case} ${mrlc_mcap_domain})
  set_tests_properties(mcap.recording.${case} PROPERTIES RUN_SERIAL TRUE TIMEOUT 400 SKIP_RETURN_CODE 77)
  math(EXPR mrlc_mcap_domain "${mrlc_mcap_domain} + 1")
endforeach()

# The logger's run.mcap (recording.mcap: true), on domain 226: a 5-trial run read by Foxglove's readers
# and equal to steps.csv, what its writers sent and what the logger received, 0 samples lost on every topic;
# lz4 and uncompressed chunks (recording.mcap_compression) read by the same readers; a logger killed by SIGKILL
# leaves a file the stream reader reads; a 20-trial run's size against steps.csv and the wall time with and
# without recording (printed).
add_test(NAME mcap.logger_recording
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/logger_recording_test.sh $<TARGET_FILE_DIR:mrlc_logger> ${PROJECT_SOURCE_DIR} 226)
set_tests_properties(mcap.logger_recording PROPERTIES RUN_SERIAL TRUE TIMEOUT 400 SKIP_RETURN_CODE 77)

# The third way to swap the sensor-noise component, on domain 232: run A (gaussian force noise) recorded by
# the logger; run B without noise, its force_sensor mrlc_force_replay --recording A's run.mcap
# (deploy/examples/replay-recording.yaml): steps.csv and summary.csv byte-equal to A's; run C with the normal
# sensor differs; a 1-trial run on a stiffer surface is told it replays another motion; 6 trials against the
# 5-trial recording refused (exit 2, the file and what is missing).
add_test(NAME mcap.sensor_swap
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sensor_swap_test.sh $<TARGET_FILE_DIR:mrlc_force_replay> ${PROJECT_SOURCE_DIR} 232)
set_tests_properties(mcap.sensor_swap PROPERTIES RUN_SERIAL TRUE TIMEOUT 400)
