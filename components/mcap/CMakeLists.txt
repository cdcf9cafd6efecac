# mrlc_mcap: the project's own MCAP writer and reader (records, chunks with zstd or lz4, indexes, summary),
# plain C++ with no DDS: mrlc_topic records and plays with it, and any component can write run.mcap with it.
# Debian 12 packages no C++ MCAP library; compression through libzstd-dev and liblz4-dev, CRC-32 through zlib1g-dev.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MRLC_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(MRLC_LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(MRLC_ZLIB REQUIRED IMPORTED_TARGET zlib)  # CRC-32: zlib's is 13x our byte-wise table

add_library(mrlc_mcap STATIC records.cc compression.cc writer.cc reader.cc)
target_include_directories(mrlc_mcap PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(mrlc_mcap PRIVATE PkgConfig::MRLC_ZSTD PkgConfig::MRLC_LZ4 PkgConfig::MRLC_ZLIB mrlc_warnings)
