# dds_pingpong -- round-trip latency benchmark through the lockstep QoS.
# Its 12-byte sample type has its own IDL (not part of the mrlc module).
mrlc_add_idl_library(mrlc_bench_idl
    IDL_FILES "${CMAKE_CURRENT_SOURCE_DIR}/bench.idl"
    INCLUDE_SUBDIR mrlc_bench_idl)

add_executable(dds_pingpong dds_pingpong.cc)
target_link_libraries(dds_pingpong PRIVATE
    mrlc_dds mrlc_idl mrlc_bench_idl CLI11::CLI11 mrlc_warnings)
