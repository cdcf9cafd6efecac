#include "mrlc/mcap/writer.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <stdexcept>

#include "mrlc/mcap/compression.h"

namespace mrlc::mcap {

const char* compression_name(Compression c) {
  switch (c) {
    case Compression::none:
      return "none";
    case Compression::lz4:
      return "lz4";
    case Compression::zstd:
      return "zstd";
  }
  return "?";
}

bool parse_compression(std::string_view text, Compression& out) {
  if (text == "none")
    out = Compression::none;
  else if (text == "lz4")
    out = Compression::lz4;
  else if (text == "zstd")
    out = Compression::zstd;
  else
    return false;
  return true;
}

Writer::Writer() = default;

Writer::~Writer() {
  if (file_ == nullptr) return;
  try {
    close();
  } catch (const std::exception& e) {
    std::cerr << "mrlc mcap writer: " << e.what() << '\n';
  }
}

void Writer::fail(const std::string& what) {
  const std::string message = "cannot write " + path_ + ": " + what;
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  throw std::runtime_error(message);
}

void Writer::write(const void* data, std::size_t size) {
  if (size == 0) return;
  if (std::fwrite(data, 1, size, file_) != size) fail(std::strerror(errno));
  if (!in_summary_) data_crc_ = crc32(data, size, data_crc_);
  position_ += size;
  stats_.file_bytes = position_;
}

void Writer::open(const std::string& path, const WriterOptions& options) {
  if (file_ != nullptr) throw std::logic_error("mrlc::mcap::Writer::open: already open");
  options_ = options;
  path_ = path;
  position_ = 0;
  data_crc_ = 0;
  in_summary_ = false;
  schemas_.clear();
  channels_.clear();
  statistics_ = Statistics{};
  chunk_indexes_.clear();
  attachment_indexes_.clear();
  metadata_indexes_.clear();
  stats_ = WriterStats{};
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  // A 1 MiB stdio buffer: a chunk goes out in few system calls.
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  write(kMagic, sizeof kMagic);
  scratch_.clear();
  append_record(scratch_, Header{options_.profile, options_.library});
  write(scratch_);
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, std::string_view data) {
  if (file_ == nullptr) throw std::logic_error("mrlc::mcap::Writer::add_schema: not open");
  for (const Schema& s : schemas_) {
    if (s.name == name && s.encoding == encoding && s.data == data) return s.id;
  }
  if (schemas_.size() >= 0xFFFE) throw std::runtime_error("mrlc::mcap::Writer: too many schemas");
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, std::string(data)};
  append_record(chunk_, s);  // in the chunk, so a reader from the start meets it before its channels
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                  const std::string& message_encoding, const StringMap& metadata) {
  if (file_ == nullptr) throw std::logic_error("mrlc::mcap::Writer::add_channel: not open");
  if (schema_id != 0 && schema_id > schemas_.size()) throw std::logic_error("mrlc::mcap::Writer: unknown schema id");
  if (channels_.size() >= 0xFFFF) throw std::runtime_error("mrlc::mcap::Writer: too many channels");
  Channel c{static_cast<std::uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  append_record(chunk_, c);
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void Writer::add_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                         std::uint64_t publish_time_ns, const void* data, std::size_t size) {
  if (file_ == nullptr) throw std::logic_error("mrlc::mcap::Writer::add_message: not open");
  if (channel_id >= channels_.size()) throw std::logic_error("mrlc::mcap::Writer: unknown channel id");
  MessageIndex& index = chunk_index_[channel_id];
  index.channel_id = channel_id;
  index.records.emplace_back(log_time_ns, chunk_.size());
  append_message(chunk_, MessageFields{channel_id, sequence, log_time_ns, publish_time_ns}, data, size);
  if (!chunk_has_messages_) {
    chunk_start_ = chunk_end_ = log_time_ns;
    chunk_has_messages_ = true;
  }
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  if (statistics_.message_count == 0) {
    statistics_.message_start_time = statistics_.message_end_time = log_time_ns;
  }
  statistics_.message_start_time = std::min(statistics_.message_start_time, log_time_ns);
  statistics_.message_end_time = std::max(statistics_.message_end_time, log_time_ns);
  ++statistics_.message_count;
  ++statistics_.channel_message_counts[channel_id];
  ++stats_.messages;
  stats_.message_bytes += size;
  if (chunk_.size() >= options_.chunk_size) close_chunk();
}

void Writer::close_chunk() {
  if (chunk_.empty()) return;
  Chunk chunk;
  chunk.message_start_time = chunk_has_messages_ ? chunk_start_ : 0;
  chunk.message_end_time = chunk_has_messages_ ? chunk_end_ : 0;
  chunk.uncompressed_size = chunk_.size();
  chunk.uncompressed_crc = crc32(chunk_.data(), chunk_.size());
  if (options_.compression == Compression::none) {
    chunk.records.swap(chunk_);
  } else {
    chunk.compression = compression_name(options_.compression);
    compress(chunk.compression, options_.zstd_level, chunk_.data(), chunk_.size(), chunk.records);
  }
  write_chunk(chunk, chunk_index_);
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

void Writer::write_chunk(const Chunk& chunk, const std::map<std::uint16_t, MessageIndex>& indexes) {
  ChunkIndex index;
  index.message_start_time = chunk.message_start_time;
  index.message_end_time = chunk.message_end_time;
  index.chunk_start_offset = position_;
  index.compression = chunk.compression;
  index.compressed_size = chunk.records.size();
  index.uncompressed_size = chunk.uncompressed_size;
  scratch_.clear();
  append_record(scratch_, chunk);
  index.chunk_length = scratch_.size();
  write(scratch_);
  const std::uint64_t indexes_start = position_;
  for (const auto& [channel, message_index] : indexes) {
    index.message_index_offsets[channel] = position_;
    scratch_.clear();
    append_record(scratch_, message_index);
    write(scratch_);
  }
  index.message_index_length = position_ - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  ++statistics_.chunk_count;
  ++stats_.chunks;
}

void Writer::copy_chunk(const Chunk& chunk, const Bytes& records) {
  if (file_ == nullptr) throw std::logic_error("mrlc::mcap::Writer::copy_chunk: not open");
  // Check every record first: a chunk refused leaves the file as it was.
  std::map<std::uint16_t, MessageIndex> indexes;
  std::vector<MessageFields> fields;
  std::uint64_t message_bytes = 0;
  std::size_t at = 0;
  while (at < records.size()) {
    const std::size_t offset = at;
    const RecordView r = next_record(records.data(), records.size(), at);
    if (r.op == Op::schema || r.op == Op::channel)
      throw std::invalid_argument("mrlc::mcap::Writer::copy_chunk: a chunk that defines schemas or channels");
    if (r.op != Op::message) continue;
    const std::uint8_t* data = nullptr;
    std::size_t size = 0;
    const MessageFields m = parse_message(r, data, size);
    if (m.channel_id >= channels_.size())
      throw std::invalid_argument("mrlc::mcap::Writer::copy_chunk: a message of channel " +
                                  std::to_string(m.channel_id) + ", not one of this file's");
    MessageIndex& index = indexes[m.channel_id];
    index.channel_id = m.channel_id;
    index.records.emplace_back(m.log_time, offset);
    fields.push_back(m);
    message_bytes += size;
  }
  close_chunk();
  write_chunk(chunk, indexes);
  for (const MessageFields& m : fields) {
    if (statistics_.message_count == 0) statistics_.message_start_time = statistics_.message_end_time = m.log_time;
    statistics_.message_start_time = std::min(statistics_.message_start_time, m.log_time);
    statistics_.message_end_time = std::max(statistics_.message_end_time, m.log_time);
    ++statistics_.message_count;
    ++statistics_.channel_message_counts[m.channel_id];
  }
  stats_.messages += fields.size();
  stats_.message_bytes += message_bytes;
}

void Writer::add_metadata(const std::string& name, const StringMap& metadata) {
  if (file_ == nullptr) throw std::logic_error("mrlc::mcap::Writer::add_metadata: not open");
  close_chunk();  // Metadata records stand outside chunks
  scratch_.clear();
  append_record(scratch_, Metadata{name, metadata});
  metadata_indexes_.push_back(MetadataIndex{position_, scratch_.size(), name});
  write(scratch_);
  ++statistics_.metadata_count;
}

void Writer::add_attachment(const std::string& name, const std::string& media_type, std::uint64_t log_time_ns,
                            std::uint64_t create_time_ns, std::string_view data) {
  if (file_ == nullptr) throw std::logic_error("mrlc::mcap::Writer::add_attachment: not open");
  close_chunk();  // Attachment records must not appear within a chunk
  scratch_.clear();
  append_record(scratch_, Attachment{log_time_ns, create_time_ns, name, media_type, std::string(data)});
  attachment_indexes_.push_back(
      AttachmentIndex{position_, scratch_.size(), log_time_ns, create_time_ns, data.size(), name, media_type});
  write(scratch_);
  ++statistics_.attachment_count;
}

void Writer::flush() {
  if (file_ == nullptr) return;
  close_chunk();
  if (std::fflush(file_) != 0) fail(std::strerror(errno));
}

void Writer::close() {
  if (file_ == nullptr) return;
  close_chunk();
  scratch_.clear();
  append_record(scratch_, DataEnd{data_crc_});
  write(scratch_);

  // The summary section, grouped by opcode, each group's place kept for its Summary Offset.
  in_summary_ = true;
  const std::uint64_t summary_start = position_;
  std::uint32_t summary_crc = 0;
  std::vector<SummaryOffset> offsets;
  auto group = [&](Op op, auto&& records) {
    if (records.empty()) return;
    scratch_.clear();
    for (const auto& r : records) append_record(scratch_, r);
    offsets.push_back(SummaryOffset{static_cast<std::uint8_t>(op), position_, scratch_.size()});
    summary_crc = crc32(scratch_.data(), scratch_.size(), summary_crc);
    write(scratch_);
  };
  statistics_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  statistics_.channel_count = static_cast<std::uint32_t>(channels_.size());
  group(Op::schema, schemas_);
  group(Op::channel, channels_);
  group(Op::statistics, std::vector<Statistics>{statistics_});
  group(Op::chunk_index, chunk_indexes_);
  group(Op::attachment_index, attachment_indexes_);
  group(Op::metadata_index, metadata_indexes_);
  const std::uint64_t summary_offset_start = position_;
  scratch_.clear();
  for (const SummaryOffset& o : offsets) append_record(scratch_, o);
  summary_crc = crc32(scratch_.data(), scratch_.size(), summary_crc);
  write(scratch_);

  // The footer: its CRC covers the summary sections and the footer up to the CRC field itself.
  scratch_.clear();
  Footer footer{summary_start, summary_offset_start, 0};
  append_record(scratch_, footer);
  footer.summary_crc = crc32(scratch_.data(), scratch_.size() - 4, summary_crc);
  scratch_.clear();
  append_record(scratch_, footer);
  write(scratch_);
  write(kMagic, sizeof kMagic);
  std::FILE* file = file_;
  file_ = nullptr;
  if (std::fclose(file) != 0) {
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  }
}

}  // namespace mrlc::mcap
