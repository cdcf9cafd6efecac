// The records of the MCAP file format (major version 0), as its specification lays them out: one struct
// per record, append_record() serialising it with its opcode and content length, parse_*() reading its
// content back. No I/O, no DDS: writer.h and reader.h are built on this.
//
// Serialisation (the specification's "Serialization" section): integers little-endian; a String is a
// uint32 byte length and the UTF-8 bytes; an Array or Map is a uint32 byte length and the elements; a
// Timestamp is a uint64 of nanoseconds; every record is <uint8 opcode><uint64 content length><content>.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mrlc::mcap {

/// The 8 bytes an MCAP file starts and ends with: 0x89 "MCAP" '0' (the major version) "\r\n".
inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum class Op : std::uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

using Bytes = std::vector<std::uint8_t>;
using StringMap = std::map<std::string, std::string>;  ///< Map<string, string>, keys sorted

/// A file or record that does not follow the specification (truncated, bad length, bad CRC, ...).
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Header {
  std::string profile;  ///< "" (no well-known profile: DDS is not one)
  std::string library;
};
struct Footer {
  std::uint64_t summary_start = 0;         ///< 0: no summary section
  std::uint64_t summary_offset_start = 0;  ///< 0: no summary offset section
  std::uint32_t summary_crc = 0;           ///< CRC32 from summary_start through summary_offset_start; 0: none
};
struct Schema {
  std::uint16_t id = 0;  ///< never 0
  std::string name;
  std::string encoding;  ///< e.g. "omgidl"
  std::string data;      ///< uint32 length-prefixed bytes
};
struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  ///< 0: no schema
  std::string topic;
  std::string message_encoding;  ///< e.g. "cdr"
  StringMap metadata;
};
/// A Message record's fixed fields; its data is everything after them (no length prefix).
struct MessageFields {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
};
inline constexpr std::size_t kMessageFieldsSize = 2 + 4 + 8 + 8;
struct Chunk {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;
  std::string compression;  ///< "", "zstd" or "lz4"
  Bytes records;            ///< uint64 length-prefixed, compressed as `compression` says
};
struct MessageIndex {
  std::uint16_t channel_id = 0;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> records;  ///< {log_time, offset in the uncompressed chunk}
};
struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;
  std::uint64_t chunk_length = 0;                                ///< the whole Chunk record, opcode and length included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  ///< channel -> file offset of its Message Index
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};
struct Attachment {
  std::uint64_t log_time = 0;
  std::uint64_t create_time = 0;
  std::string name;
  std::string media_type;
  std::string data;  ///< uint64 length-prefixed; a CRC32 of all preceding fields follows
};
struct AttachmentIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::uint64_t log_time = 0;
  std::uint64_t create_time = 0;
  std::uint64_t data_size = 0;
  std::string name;
  std::string media_type;
};
struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};
struct Metadata {
  std::string name;
  StringMap metadata;
};
struct MetadataIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::string name;
};
struct SummaryOffset {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0;
  std::uint64_t group_length = 0;
};
struct DataEnd {
  std::uint32_t data_section_crc = 0;  ///< CRC32 of every byte before this record, leading magic included
};

/// CRC-32 (the ISO-HDLC / zlib one: reflected polynomial 0xEDB88320, initial and final XOR 0xFFFFFFFF),
/// chained: crc32(b, crc32(a)) == crc32(a + b).
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t previous = 0);

// Serialisation of one record, opcode and content length included, appended to `out`.
void append_record(Bytes& out, const Header& r);
void append_record(Bytes& out, const Footer& r);
void append_record(Bytes& out, const Schema& r);
void append_record(Bytes& out, const Channel& r);
void append_message(Bytes& out, const MessageFields& fields, const void* data, std::size_t size);
void append_record(Bytes& out, const Chunk& r);
void append_record(Bytes& out, const MessageIndex& r);
void append_record(Bytes& out, const ChunkIndex& r);
void append_record(Bytes& out, const Attachment& r);  ///< with its CRC
void append_record(Bytes& out, const AttachmentIndex& r);
void append_record(Bytes& out, const Statistics& r);
void append_record(Bytes& out, const Metadata& r);
void append_record(Bytes& out, const MetadataIndex& r);
void append_record(Bytes& out, const SummaryOffset& r);
void append_record(Bytes& out, const DataEnd& r);

/// One record found in a byte range: its opcode and content.
struct RecordView {
  Op op{};
  const std::uint8_t* content = nullptr;
  std::size_t size = 0;
};
/// The record at data[offset..], advancing offset past it; throws FormatError if it does not fit in `size`.
RecordView next_record(const std::uint8_t* data, std::size_t size, std::size_t& offset);

// Parsing of one record's content (as in RecordView). Fields added by later minor versions are ignored.
Header parse_header(const RecordView& r);
Footer parse_footer(const RecordView& r);
Schema parse_schema(const RecordView& r);
Channel parse_channel(const RecordView& r);
/// The fixed fields; `data`/`data_size` are set to the message's bytes (inside the record).
MessageFields parse_message(const RecordView& r, const std::uint8_t*& data, std::size_t& data_size);
Chunk parse_chunk(const RecordView& r);
MessageIndex parse_message_index(const RecordView& r);
ChunkIndex parse_chunk_index(const RecordView& r);
Attachment parse_attachment(const RecordView& r);  ///< checks the CRC when it is not 0
AttachmentIndex parse_attachment_index(const RecordView& r);
Statistics parse_statistics(const RecordView& r);
Metadata parse_metadata(const RecordView& r);
MetadataIndex parse_metadata_index(const RecordView& r);
SummaryOffset parse_summary_offset(const RecordView& r);
DataEnd parse_data_end(const RecordView& r);

}  // namespace mrlc::mcap
