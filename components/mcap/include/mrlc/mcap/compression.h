// Chunk compression: zstd (libzstd) and lz4 (liblz4, the LZ4 frame format, as MCAP's "lz4" means).
#pragma once

#include <cstddef>
#include <string>

#include "mrlc/mcap/records.h"

namespace mrlc::mcap {

/// Compresses `size` bytes with "zstd" (at `zstd_level`) or "lz4" into `out` (replaced).
void compress(const std::string& compression, int zstd_level, const std::uint8_t* data, std::size_t size, Bytes& out);
/// The largest uncompressed chunk decompress() accepts (256 MiB).
inline constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{256} << 20;

/// Decompresses a chunk's records: "" (a copy), "zstd" or "lz4"; throws FormatError if the result is not
/// exactly `uncompressed_size` bytes, that is over kMaxChunkBytes, or the algorithm is unknown.
void decompress(const std::string& compression, const Bytes& in, std::uint64_t uncompressed_size, Bytes& out);

}  // namespace mrlc::mcap
