# dds_pingpong -- round-trip latency benchmark through the lockstep QoS.
# Its 12-byte sample type has its own IDL (not part of the mrlc module).
mrlc_add_idl_library(mrlc_bench_idl
    IDL_FILES "${CMAKE_CURRENT_SOURCE_DIR}/bench.idl"
    INCLUDE_SUBDIR mrlc_bench_idl)

# Its statistics and --json report (no DDS), a library of their own for the unit tests.
add_library(mrlc_bench_rtt_report STATIC rtt_report.cc)
target_include_directories(mrlc_bench_rtt_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrlc_bench_rtt_report PUBLIC nlohmann_json::nlohmann_json PRIVATE mrlc_warnings)

add_executable(dds_pingpong dds_pingpong.cc)
target_link_libraries(dds_pingpong PRIVATE
    mrlc_dds mrlc_idl mrlc_bench_idl mrlc_bench_rtt_report CLI11::CLI11 mrlc_warnings)
