#include "mrlc/mcap/records.h"

#include <zlib.h>

#include <cstring>
#include <limits>

namespace mrlc::mcap {

namespace {

// ------------------------------------------------------------------------------------------------
// Writing

void put_u8(Bytes& out, std::uint8_t v) { out.push_back(v); }
void put_u16(Bytes& out, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u32(Bytes& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u64(Bytes& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_raw(Bytes& out, const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  out.insert(out.end(), p, p + size);
}
std::uint32_t length32(std::size_t size) {
  if (size > std::numeric_limits<std::uint32_t>::max()) throw FormatError("a string, map or array over 4 GiB");
  return static_cast<std::uint32_t>(size);
}
void put_string(Bytes& out, std::string_view s) {
  put_u32(out, length32(s.size()));
  put_raw(out, s.data(), s.size());
}
void put_string_map(Bytes& out, const StringMap& m) {
  std::size_t size = 0;
  for (const auto& [k, v] : m) size += 8 + k.size() + v.size();
  put_u32(out, length32(size));
  for (const auto& [k, v] : m) {
    put_string(out, k);
    put_string(out, v);
  }
}
void put_u16_u64_map(Bytes& out, const std::map<std::uint16_t, std::uint64_t>& m) {
  put_u32(out, length32(m.size() * 10));
  for (const auto& [k, v] : m) {
    put_u16(out, k);
    put_u64(out, v);
  }
}

/// Opens a record: opcode and a length placeholder; close_record() fills the length in.
std::size_t open_record(Bytes& out, Op op) {
  put_u8(out, static_cast<std::uint8_t>(op));
  const std::size_t at = out.size();
  put_u64(out, 0);
  return at;
}
void close_record(Bytes& out, std::size_t length_at) {
  const std::uint64_t length = out.size() - length_at - 8;
  for (int i = 0; i < 8; ++i)
    out[length_at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(length >> (8 * i));
}

// ------------------------------------------------------------------------------------------------
// Reading

class Cursor {
 public:
  Cursor(const RecordView& r, const char* what) : p_(r.content), end_(r.content + r.size), what_(what) {}

  std::uint8_t u8() { return take(1)[0]; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(little(take(2), 2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(little(take(4), 4)); }
  std::uint64_t u64() { return little(take(8), 8); }
  std::string string() {
    const std::uint32_t n = u32();
    const std::uint8_t* s = take(n);
    return std::string(reinterpret_cast<const char*>(s), n);
  }
  StringMap string_map() {
    const std::uint32_t n = u32();
    Cursor inner(*this, take(n));
    StringMap out;
    while (!inner.done()) {
      std::string k = inner.string();
      out[std::move(k)] = inner.string();
    }
    return out;
  }
  std::map<std::uint16_t, std::uint64_t> u16_u64_map() {
    const std::uint32_t n = u32();
    Cursor inner(*this, take(n));
    std::map<std::uint16_t, std::uint64_t> out;
    while (!inner.done()) {
      const std::uint16_t k = inner.u16();
      out[k] = inner.u64();
    }
    return out;
  }
  const std::uint8_t* take(std::uint64_t n) {
    if (n > static_cast<std::uint64_t>(end_ - p_)) {
      throw FormatError(std::string("truncated ") + what_ + " record");
    }
    const std::uint8_t* at = p_;
    p_ += n;
    return at;
  }
  bool done() const { return p_ == end_; }
  const std::uint8_t* position() const { return p_; }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }

 private:
  Cursor(const Cursor& outer, const std::uint8_t* start) : p_(start), end_(outer.p_), what_(outer.what_) {}
  static std::uint64_t little(const std::uint8_t* b, int n) {
    std::uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = v << 8 | b[i];
    return v;
  }
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  const char* what_;
};

void expect(const RecordView& r, Op op, const char* what) {
  if (r.op != op) throw FormatError(std::string("expected a ") + what + " record");
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t previous) {
  // zlib's CRC-32 is MCAP's (ISO-HDLC, the same chaining), 13x faster than a byte-wise table here (5.5 GB/s
  // against 0.41 GB/s on 64 MiB): it checks every chunk a reader reads and every byte a writer writes.
  return static_cast<std::uint32_t>(::crc32_z(previous, static_cast<const Bytef*>(data), size));
}

void append_record(Bytes& out, const Header& r) {
  const std::size_t at = open_record(out, Op::header);
  put_string(out, r.profile);
  put_string(out, r.library);
  close_record(out, at);
}

void append_record(Bytes& out, const Footer& r) {
  const std::size_t at = open_record(out, Op::footer);
  put_u64(out, r.summary_start);
  put_u64(out, r.summary_offset_start);
  put_u32(out, r.summary_crc);
  close_record(out, at);
}

void append_record(Bytes& out, const Schema& r) {
  const std::size_t at = open_record(out, Op::schema);
  put_u16(out, r.id);
  put_string(out, r.name);
  put_string(out, r.encoding);
  put_string(out, r.data);
  close_record(out, at);
}

void append_record(Bytes& out, const Channel& r) {
  const std::size_t at = open_record(out, Op::channel);
  put_u16(out, r.id);
  put_u16(out, r.schema_id);
  put_string(out, r.topic);
  put_string(out, r.message_encoding);
  put_string_map(out, r.metadata);
  close_record(out, at);
}

void append_message(Bytes& out, const MessageFields& f, const void* data, std::size_t size) {
  put_u8(out, static_cast<std::uint8_t>(Op::message));
  put_u64(out, kMessageFieldsSize + size);
  put_u16(out, f.channel_id);
  put_u32(out, f.sequence);
  put_u64(out, f.log_time);
  put_u64(out, f.publish_time);
  put_raw(out, data, size);
}

void append_record(Bytes& out, const Chunk& r) {
  const std::size_t at = open_record(out, Op::chunk);
  put_u64(out, r.message_start_time);
  put_u64(out, r.message_end_time);
  put_u64(out, r.uncompressed_size);
  put_u32(out, r.uncompressed_crc);
  put_string(out, r.compression);
  put_u64(out, r.records.size());
  put_raw(out, r.records.data(), r.records.size());
  close_record(out, at);
}

void append_record(Bytes& out, const MessageIndex& r) {
  const std::size_t at = open_record(out, Op::message_index);
  put_u16(out, r.channel_id);
  put_u32(out, length32(r.records.size() * 16));
  for (const auto& [time, offset] : r.records) {
    put_u64(out, time);
    put_u64(out, offset);
  }
  close_record(out, at);
}

void append_record(Bytes& out, const ChunkIndex& r) {
  const std::size_t at = open_record(out, Op::chunk_index);
  put_u64(out, r.message_start_time);
  put_u64(out, r.message_end_time);
  put_u64(out, r.chunk_start_offset);
  put_u64(out, r.chunk_length);
  put_u16_u64_map(out, r.message_index_offsets);
  put_u64(out, r.message_index_length);
  put_string(out, r.compression);
  put_u64(out, r.compressed_size);
  put_u64(out, r.uncompressed_size);
  close_record(out, at);
}

void append_record(Bytes& out, const Attachment& r) {
  const std::size_t at = open_record(out, Op::attachment);
  const std::size_t fields = out.size();
  put_u64(out, r.log_time);
  put_u64(out, r.create_time);
  put_string(out, r.name);
  put_string(out, r.media_type);
  put_u64(out, r.data.size());
  put_raw(out, r.data.data(), r.data.size());
  put_u32(out, crc32(out.data() + fields, out.size() - fields));
  close_record(out, at);
}

void append_record(Bytes& out, const AttachmentIndex& r) {
  const std::size_t at = open_record(out, Op::attachment_index);
  put_u64(out, r.offset);
  put_u64(out, r.length);
  put_u64(out, r.log_time);
  put_u64(out, r.create_time);
  put_u64(out, r.data_size);
  put_string(out, r.name);
  put_string(out, r.media_type);
  close_record(out, at);
}

void append_record(Bytes& out, const Statistics& r) {
  const std::size_t at = open_record(out, Op::statistics);
  put_u64(out, r.message_count);
  put_u16(out, r.schema_count);
  put_u32(out, r.channel_count);
  put_u32(out, r.attachment_count);
  put_u32(out, r.metadata_count);
  put_u32(out, r.chunk_count);
  put_u64(out, r.message_start_time);
  put_u64(out, r.message_end_time);
  put_u16_u64_map(out, r.channel_message_counts);
  close_record(out, at);
}

void append_record(Bytes& out, const Metadata& r) {
  const std::size_t at = open_record(out, Op::metadata);
  put_string(out, r.name);
  put_string_map(out, r.metadata);
  close_record(out, at);
}

void append_record(Bytes& out, const MetadataIndex& r) {
  const std::size_t at = open_record(out, Op::metadata_index);
  put_u64(out, r.offset);
  put_u64(out, r.length);
  put_string(out, r.name);
  close_record(out, at);
}

void append_record(Bytes& out, const SummaryOffset& r) {
  const std::size_t at = open_record(out, Op::summary_offset);
  put_u8(out, r.group_opcode);
  put_u64(out, r.group_start);
  put_u64(out, r.group_length);
  close_record(out, at);
}

void append_record(Bytes& out, const DataEnd& r) {
  const std::size_t at = open_record(out, Op::data_end);
  put_u32(out, r.data_section_crc);
  close_record(out, at);
}

RecordView next_record(const std::uint8_t* data, std::size_t size, std::size_t& offset) {
  if (size < offset || size - offset < 9) throw FormatError("truncated record header");
  RecordView r;
  r.op = static_cast<Op>(data[offset]);
  std::uint64_t length = 0;
  for (int i = 7; i >= 0; --i) length = length << 8 | data[offset + 1 + static_cast<std::size_t>(i)];
  if (length > size - offset - 9) throw FormatError("a record longer than what holds it");
  r.content = data + offset + 9;
  r.size = static_cast<std::size_t>(length);
  offset += 9 + r.size;
  return r;
}

Header parse_header(const RecordView& r) {
  expect(r, Op::header, "Header");
  Cursor c(r, "Header");
  Header h;
  h.profile = c.string();
  h.library = c.string();
  return h;
}

Footer parse_footer(const RecordView& r) {
  expect(r, Op::footer, "Footer");
  Cursor c(r, "Footer");
  Footer f;
  f.summary_start = c.u64();
  f.summary_offset_start = c.u64();
  f.summary_crc = c.u32();
  return f;
}

Schema parse_schema(const RecordView& r) {
  expect(r, Op::schema, "Schema");
  Cursor c(r, "Schema");
  Schema s;
  s.id = c.u16();
  s.name = c.string();
  s.encoding = c.string();
  s.data = c.string();
  return s;
}

Channel parse_channel(const RecordView& r) {
  expect(r, Op::channel, "Channel");
  Cursor c(r, "Channel");
  Channel ch;
  ch.id = c.u16();
  ch.schema_id = c.u16();
  ch.topic = c.string();
  ch.message_encoding = c.string();
  ch.metadata = c.string_map();
  return ch;
}

MessageFields parse_message(const RecordView& r, const std::uint8_t*& data, std::size_t& data_size) {
  expect(r, Op::message, "Message");
  Cursor c(r, "Message");
  MessageFields f;
  f.channel_id = c.u16();
  f.sequence = c.u32();
  f.log_time = c.u64();
  f.publish_time = c.u64();
  data = c.position();
  data_size = c.remaining();
  return f;
}

Chunk parse_chunk(const RecordView& r) {
  expect(r, Op::chunk, "Chunk");
  Cursor c(r, "Chunk");
  Chunk ch;
  ch.message_start_time = c.u64();
  ch.message_end_time = c.u64();
  ch.uncompressed_size = c.u64();
  ch.uncompressed_crc = c.u32();
  ch.compression = c.string();
  const std::uint64_t n = c.u64();
  const std::uint8_t* p = c.take(n);
  ch.records.assign(p, p + n);
  return ch;
}

MessageIndex parse_message_index(const RecordView& r) {
  expect(r, Op::message_index, "Message Index");
  Cursor c(r, "Message Index");
  MessageIndex m;
  m.channel_id = c.u16();
  const std::uint32_t n = c.u32();
  if (n % 16 != 0) throw FormatError("a Message Index whose array is not of 16-byte entries");
  for (std::uint32_t i = 0; i < n / 16; ++i) {
    const std::uint64_t time = c.u64();
    m.records.emplace_back(time, c.u64());
  }
  return m;
}

ChunkIndex parse_chunk_index(const RecordView& r) {
  expect(r, Op::chunk_index, "Chunk Index");
  Cursor c(r, "Chunk Index");
  ChunkIndex i;
  i.message_start_time = c.u64();
  i.message_end_time = c.u64();
  i.chunk_start_offset = c.u64();
  i.chunk_length = c.u64();
  i.message_index_offsets = c.u16_u64_map();
  i.message_index_length = c.u64();
  i.compression = c.string();
  i.compressed_size = c.u64();
  i.uncompressed_size = c.u64();
  return i;
}

Attachment parse_attachment(const RecordView& r) {
  expect(r, Op::attachment, "Attachment");
  Cursor c(r, "Attachment");
  Attachment a;
  a.log_time = c.u64();
  a.create_time = c.u64();
  a.name = c.string();
  a.media_type = c.string();
  const std::uint64_t n = c.u64();
  const std::uint8_t* p = c.take(n);
  a.data.assign(reinterpret_cast<const char*>(p), n);
  const std::size_t covered = static_cast<std::size_t>(c.position() - r.content);
  const std::uint32_t crc = c.u32();
  if (crc != 0 && crc != crc32(r.content, covered)) throw FormatError("Attachment '" + a.name + "': bad CRC");
  return a;
}

AttachmentIndex parse_attachment_index(const RecordView& r) {
  expect(r, Op::attachment_index, "Attachment Index");
  Cursor c(r, "Attachment Index");
  AttachmentIndex a;
  a.offset = c.u64();
  a.length = c.u64();
  a.log_time = c.u64();
  a.create_time = c.u64();
  a.data_size = c.u64();
  a.name = c.string();
  a.media_type = c.string();
  return a;
}

Statistics parse_statistics(const RecordView& r) {
  expect(r, Op::statistics, "Statistics");
  Cursor c(r, "Statistics");
  Statistics s;
  s.message_count = c.u64();
  s.schema_count = c.u16();
  s.channel_count = c.u32();
  s.attachment_count = c.u32();
  s.metadata_count = c.u32();
  s.chunk_count = c.u32();
  s.message_start_time = c.u64();
  s.message_end_time = c.u64();
  s.channel_message_counts = c.u16_u64_map();
  return s;
}

Metadata parse_metadata(const RecordView& r) {
  expect(r, Op::metadata, "Metadata");
  Cursor c(r, "Metadata");
  Metadata m;
  m.name = c.string();
  m.metadata = c.string_map();
  return m;
}

MetadataIndex parse_metadata_index(const RecordView& r) {
  expect(r, Op::metadata_index, "Metadata Index");
  Cursor c(r, "Metadata Index");
  MetadataIndex m;
  m.offset = c.u64();
  m.length = c.u64();
  m.name = c.string();
  return m;
}

SummaryOffset parse_summary_offset(const RecordView& r) {
  expect(r, Op::summary_offset, "Summary Offset");
  Cursor c(r, "Summary Offset");
  SummaryOffset s;
  s.group_opcode = c.u8();
  s.group_start = c.u64();
  s.group_length = c.u64();
  return s;
}

DataEnd parse_data_end(const RecordView& r) {
  expect(r, Op::data_end, "Data End");
  Cursor c(r, "Data End");
  DataEnd d;
  d.data_section_crc = c.u32();
  return d;
}

}  // namespace mrlc::mcap
