# Tests of the DDS layer (plain executables: they fork/exec themselves).
# Each test has its own private domain id, MRLC_TEST_DOMAIN_BASE + n, inside
# 170..230, so tests may run in parallel (ctest -j) and never meet a real
# deployment (domain 0).
set(MRLC_TEST_DOMAIN_BASE 200 CACHE STRING "First DDS domain id used by the tests")

add_executable(dds_profiles_test profiles_test.cc)
target_link_libraries(dds_profiles_test PRIVATE mrlc_dds mrlc_idl CLI11::CLI11 mrlc_warnings)

add_executable(dds_exchange_test exchange_test.cc)
target_link_libraries(dds_exchange_test PRIVATE mrlc_dds mrlc_idl CLI11::CLI11 mrlc_warnings)

set(profiles --profiles "${MRLC_DDS_PROFILES}")
function(mrlc_dds_test name offset)
    math(EXPR domain "${MRLC_TEST_DOMAIN_BASE} + ${offset}")
    add_test(NAME ${name} COMMAND ${ARGN} --domain ${domain})
    set_tests_properties(${name} PROPERTIES TIMEOUT 60)
endfunction()

# XML accepted without Fast DDS errors/warnings, QoS as designed, every
# topic class matches and passes a sample.
mrlc_dds_test(dds.profiles 0 dds_profiles_test ${profiles})
# Two processes: one JointState, bit-identical; TypeObject sent, TypeInformation not.
mrlc_dds_test(dds.exchange.joint_state 1 dds_exchange_test joint_state ${profiles})
# Late joiner gets the current FeedforwardProfile (transient-local, keep-last 1).
mrlc_dds_test(dds.exchange.late_joiner 2 dds_exchange_test late_joiner ${profiles} --steps 720)
# Largest profile (IDL bound, 196 KB) over UDP only: fragmentation ... Both processes check, from
# /proc/self, that they own UDP sockets and no Fast DDS shared-memory file ...
mrlc_dds_test(dds.exchange.late_joiner_max_udp 3
              dds_exchange_test late_joiner ${profiles} --steps 8192 --transport udp)
# ... and over shared memory only: shared-memory files in /dev/shm mapped, no UDP socket.
mrlc_dds_test(dds.exchange.late_joiner_max_shm 4
              dds_exchange_test late_joiner ${profiles} --steps 8192 --transport shm)


# The trace chunks (no DDS traffic): boundaries, shape checks, whole-or-nothing assembly.
add_executable(dds_trace_tests trace_test.cc)
target_link_libraries(dds_trace_tests PRIVATE mrlc_dds_trace GTest::gtest_main mrlc_warnings)
mrlc_unit_test(dds_trace_tests TEST_PREFIX dds.)

# The peer check (no DDS traffic): discovery callbacks made by hand; a sample is a peer's only for this run's
# token, robot and the role that owns the topic.
add_executable(dds_peers_tests peers_test.cc)
target_link_libraries(dds_peers_tests PRIVATE mrlc_dds_peers GTest::gtest_main mrlc_warnings)
mrlc_unit_test(dds_peers_tests TEST_PREFIX dds.)

# dds_pingpong's statistics and --json report (no DDS): percentiles, members, exact doubles.
add_executable(dds_rtt_report_tests rtt_report_test.cc)
target_link_libraries(dds_rtt_report_tests PRIVATE mrlc_bench_rtt_report GTest::gtest_main mrlc_warnings)
mrlc_unit_test(dds_rtt_report_tests TEST_PREFIX dds.)
