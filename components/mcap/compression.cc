#include "mrlc/mcap/compression.h"

#include <lz4frame.h>
#include <zstd.h>

namespace mrlc::mcap {

void compress(const std::string& compression, int zstd_level, const std::uint8_t* data, std::size_t size, Bytes& out) {
  if (compression == "zstd") {
    out.resize(ZSTD_compressBound(size));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), data, size, zstd_level);
    if (ZSTD_isError(n)) throw FormatError(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
  } else if (compression == "lz4") {
    LZ4F_preferences_t preferences{};
    preferences.frameInfo.contentSize = size;  // lets a reader size its buffer
    out.resize(LZ4F_compressFrameBound(size, &preferences));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), data, size, &preferences);
    if (LZ4F_isError(n)) throw FormatError(std::string("lz4: ") + LZ4F_getErrorName(n));
    out.resize(n);
  } else {
    throw FormatError("unknown compression '" + compression + "'");
  }
}

void decompress(const std::string& compression, const Bytes& in, std::uint64_t uncompressed_size, Bytes& out) {
  if (compression.empty()) {
    if (in.size() != uncompressed_size)
      throw FormatError("an uncompressed chunk whose size is not its uncompressed_size");
    out = in;
    return;
  }
  // A chunk's uncompressed_size is the file's word: bound it before allocating it (a hostile or damaged file
  // must not take the memory). Writers chunk at 1 MiB or so (ours, the mcap CLI, rosbag2's 768 KiB).
  if (uncompressed_size > kMaxChunkBytes)
    throw FormatError("a chunk that says it holds " + std::to_string(uncompressed_size) + " bytes uncompressed, over " +
                      std::to_string(kMaxChunkBytes));
  out.resize(static_cast<std::size_t>(uncompressed_size));
  if (compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n)) throw FormatError(std::string("zstd: ") + ZSTD_getErrorName(n));
    if (n != uncompressed_size) throw FormatError("a zstd chunk that decompresses to another size than it says");
    return;
  }
  if (compression == "lz4") {
    LZ4F_dctx* context = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&context, LZ4F_VERSION))) throw FormatError("lz4: no context");
    std::size_t done_in = 0, done_out = 0;
    std::size_t status = 1;
    while (status != 0 && done_in < in.size()) {
      std::size_t in_size = in.size() - done_in, out_size = out.size() - done_out;
      status = LZ4F_decompress(context, out.data() + done_out, &out_size, in.data() + done_in, &in_size, nullptr);
      if (LZ4F_isError(status)) {
        LZ4F_freeDecompressionContext(context);
        throw FormatError(std::string("lz4: ") + LZ4F_getErrorName(status));
      }
      done_in += in_size;
      done_out += out_size;
      if (in_size == 0 && out_size == 0) break;
    }
    LZ4F_freeDecompressionContext(context);
    if (status != 0 || done_out != uncompressed_size) {
      throw FormatError("an lz4 chunk that decompresses to another size than it says");
    }
    return;
  }
  throw FormatError("unknown compression '" + compression + "'");
}

}  // namespace mrlc::mcap
