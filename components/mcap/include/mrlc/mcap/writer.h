// mrlc::mcap::Writer: writes an MCAP file (https://mcap.dev/spec, major version 0), plain C++ with no DDS,
// for mrlc_topic record and for any program of the project that records (the logger can use it as it is).
//
//   mrlc::mcap::Writer w;
//   w.open("run.mcap", {mrlc::mcap::Compression::zstd});
//   const auto schema = w.add_schema("mrlc::msg::JointState", "omgidl", idl_text);
//   const auto channel = w.add_channel(schema, "mrlc/robot0/joint_state", "cdr", {{"reliability", "RELIABLE"}});
//   w.add_message(channel, sequence, log_time_ns, publish_time_ns, cdr_bytes, cdr_size);
//   w.add_metadata("recording", {{"lost.mrlc/robot0/joint_state", "0"}});
//   w.close();
//
// The file: magic, Header, the data section (Chunks of Schema, Channel and Message records, each followed by
// one Message Index per channel in it; Attachments and Metadata between chunks), Data End with the data
// section's CRC, the summary section (Schemas, Channels, Statistics, Chunk Indexes, Attachment Indexes,
// Metadata Indexes, each group once), the Summary Offsets of those groups, Footer, magic. Readers can seek:
// the footer points at the summary, the chunk indexes at the chunks and their message indexes.
//
// Not thread-safe: one thread calls it, or the caller locks. Errors (a write that fails, a full disk) throw
// std::runtime_error naming the file; after one the file is incomplete (no summary).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "mrlc/mcap/records.h"

namespace mrlc::mcap {

enum class Compression { none, lz4, zstd };

/// "none", "lz4", "zstd" (what a Chunk record names: "", "lz4", "zstd").
const char* compression_name(Compression c);
/// Parses "none" | "lz4" | "zstd"; false for anything else.
bool parse_compression(std::string_view text, Compression& out);

struct WriterOptions {
  /// zstd by default: at its fastest level it still compresses the recordings about as well as lz4 does
  /// twice over, and it is what the MCAP tools write by default (README: Recording).
  Compression compression = Compression::zstd;
  int zstd_level = 1;
  /// A chunk is closed (compressed, written, indexed) once its uncompressed records reach this size.
  std::size_t chunk_size = 1 << 20;
  std::string profile;  ///< the Header's profile: "" (DDS is not one of the well-known profiles)
  std::string library = "mrlc mcap writer";
};

/// Counts so far (close() completes them).
struct WriterStats {
  std::uint64_t messages = 0;
  std::uint64_t message_bytes = 0;  ///< message data only
  std::uint64_t file_bytes = 0;     ///< written to the file so far (an open chunk not yet)
  std::uint32_t chunks = 0;
};

class Writer {
 public:
  Writer();
  ~Writer();  ///< closes the file if still open (errors then only to stderr)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Creates (truncates) `path` and writes the magic and the Header.
  void open(const std::string& path, const WriterOptions& options = {});
  bool is_open() const { return file_ != nullptr; }

  /// A schema; its id (1, 2, ...). The same name, encoding and data again returns the first id.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, std::string_view data);
  /// A channel of `schema_id` (0: none); its id (0, 1, ...).
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                            const StringMap& metadata = {});
  /// One message: times in ns (Unix epoch here); `sequence` the publisher's counter (or ours).
  void add_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, const void* data, std::size_t size);
  /// Copies a chunk of another file as it is, its compressed bytes untouched (no recompression: what a
  /// recording that carries over part of an earlier one wants, fast): `chunk` as parsed, `records` its
  /// records uncompressed (for the message indexes and statistics). Its messages must be of this file's
  /// channels, and it may hold no Schema or Channel record (std::invalid_argument otherwise, nothing
  /// written). The open chunk is closed first.
  void copy_chunk(const Chunk& chunk, const Bytes& records);
  /// A named Metadata record (indexed in the summary).
  void add_metadata(const std::string& name, const StringMap& metadata);
  /// An Attachment record (indexed in the summary).
  void add_attachment(const std::string& name, const std::string& media_type, std::uint64_t log_time_ns,
                      std::uint64_t create_time_ns, std::string_view data);
  /// Closes the open chunk and flushes the file (a crash after it still leaves every message so far on disk).
  void flush();
  /// The last chunk, Data End, the summary, the footer; then closes the file. Throws on a write error.
  void close();

  const WriterStats& stats() const { return stats_; }
  /// Messages per channel id so far.
  const std::map<std::uint16_t, std::uint64_t>& channel_message_counts() const {
    return statistics_.channel_message_counts;
  }

 private:
  void write(const void* data, std::size_t size);
  void write(const Bytes& bytes) { write(bytes.data(), bytes.size()); }
  void close_chunk();
  /// The Chunk record, its Message Indexes, its Chunk Index.
  void write_chunk(const Chunk& chunk, const std::map<std::uint16_t, MessageIndex>& indexes);
  void fail(const std::string& what);

  WriterOptions options_;
  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t position_ = 0;
  std::uint32_t data_crc_ = 0;
  bool in_summary_ = false;

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  Statistics statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<AttachmentIndex> attachment_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
  WriterStats stats_;

  // The open chunk: its records uncompressed, its message times and per-channel index.
  Bytes chunk_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<std::uint16_t, MessageIndex> chunk_index_;
  Bytes scratch_;  ///< a record being built, or a compressed chunk
  Bytes compressed_;
};

}  // namespace mrlc::mcap
