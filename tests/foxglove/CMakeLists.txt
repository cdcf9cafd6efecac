# mrlc_topic serve against Foxglove's own client library (@foxglove/ws-protocol) and decoder
# (@foxglove/omgidl-serialization) under Node, beside a 20-trial lockstep run on domain 210, TCP port 18766
# (127.0.0.1 only): decoded values equal steps.csv and summary.csv, a stalled client gets drops and leaves
# steps.csv byte-equal to the in-process run, hostile messages are refused. Exit 77 only when npm cannot
# reach its registry (tests/mcap/node_setup.sh).
add_test(NAME foxglove.live
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_test.sh $<TARGET_FILE_DIR:mrlc_topic> ${PROJECT_SOURCE_DIR} 210 18766)
set_tests_properties(foxglove.live PROPERTIES RUN_SERIAL TRUE TIMEOUT 400 SKIP_RETURN_CODE 77)
