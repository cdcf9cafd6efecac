#include "mrlc/mcap/reader.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "mrlc/mcap/compression.h"

namespace mrlc::mcap {

namespace {
constexpr std::size_t kFooterRecordSize = 1 + 8 + 8 + 8 + 4;
}

Reader::~Reader() {
  if (file_ != nullptr) std::fclose(file_);
}

Bytes Reader::read_at(std::uint64_t offset, std::uint64_t size) {
  if (offset > file_size_ || size > file_size_ - offset) {
    throw FormatError(path_ + ": a record past the end of the file");
  }
  Bytes out(static_cast<std::size_t>(size));
  if (fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0 ||
      std::fread(out.data(), 1, out.size(), file_) != out.size()) {
    throw std::runtime_error("cannot read " + path_ + ": " + std::strerror(errno));
  }
  return out;
}

void Reader::open(const std::string& path) {
  path_ = path;
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  if (fseeko(file_, 0, SEEK_END) != 0) throw std::runtime_error("cannot read " + path + ": " + std::strerror(errno));
  file_size_ = static_cast<std::uint64_t>(ftello(file_));
  if (file_size_ < 2 * sizeof kMagic + kFooterRecordSize) throw FormatError(path + ": too short for an MCAP file");

  const Bytes head = read_at(0, std::min<std::uint64_t>(file_size_, 4096));
  if (!std::equal(kMagic, kMagic + 8, head.begin())) throw FormatError(path + ": not an MCAP file (no magic)");
  std::size_t at = sizeof kMagic;
  summary_.header = parse_header(next_record(head.data(), head.size(), at));

  const Bytes tail = read_at(file_size_ - sizeof kMagic - kFooterRecordSize, sizeof kMagic + kFooterRecordSize);
  if (!std::equal(kMagic, kMagic + 8, tail.begin() + kFooterRecordSize)) {
    throw FormatError(path + ": no trailing magic (an interrupted recording?)");
  }
  at = 0;
  const Footer footer = parse_footer(next_record(tail.data(), kFooterRecordSize, at));
  if (footer.summary_start == 0) throw FormatError(path + ": no summary section");
  const std::uint64_t footer_start = file_size_ - sizeof kMagic - kFooterRecordSize;
  if (footer.summary_start > footer_start) throw FormatError(path + ": summary start past the footer");
  const Bytes summary = read_at(footer.summary_start, footer_start - footer.summary_start);
  if (footer.summary_crc != 0) {
    const std::uint32_t crc = crc32(tail.data(), kFooterRecordSize - 4, crc32(summary.data(), summary.size()));
    if (crc != footer.summary_crc) throw FormatError(path + ": bad summary CRC");
  }
  const std::size_t summary_end = footer.summary_offset_start != 0
                                      ? static_cast<std::size_t>(footer.summary_offset_start - footer.summary_start)
                                      : summary.size();
  at = 0;
  while (at < summary_end) {
    const RecordView r = next_record(summary.data(), summary_end, at);
    switch (r.op) {
      case Op::schema: {
        Schema s = parse_schema(r);
        summary_.schemas[s.id] = std::move(s);
        break;
      }
      case Op::channel: {
        Channel c = parse_channel(r);
        summary_.channels[c.id] = std::move(c);
        break;
      }
      case Op::statistics:
        summary_.statistics = parse_statistics(r);
        summary_.has_statistics = true;
        break;
      case Op::chunk_index:
        summary_.chunk_indexes.push_back(parse_chunk_index(r));
        break;
      case Op::attachment_index:
        summary_.attachment_indexes.push_back(parse_attachment_index(r));
        break;
      case Op::metadata_index:
        summary_.metadata_indexes.push_back(parse_metadata_index(r));
        break;
      default:
        break;  // records of later versions
    }
  }
  std::stable_sort(
      summary_.chunk_indexes.begin(), summary_.chunk_indexes.end(),
      [](const ChunkIndex& a, const ChunkIndex& b) { return a.message_start_time < b.message_start_time; });
}

std::vector<Metadata> Reader::metadata(const std::string& name) {
  std::vector<Metadata> out;
  for (const MetadataIndex& index : summary_.metadata_indexes) {
    if (index.name != name) continue;
    const Bytes bytes = read_at(index.offset, index.length);
    std::size_t at = 0;
    out.push_back(parse_metadata(next_record(bytes.data(), bytes.size(), at)));
  }
  return out;
}

std::vector<Attachment> Reader::attachments(const std::string& name) {
  std::vector<Attachment> out;
  for (const AttachmentIndex& index : summary_.attachment_indexes) {
    if (index.name != name) continue;
    const Bytes bytes = read_at(index.offset, index.length);
    std::size_t at = 0;
    out.push_back(parse_attachment(next_record(bytes.data(), bytes.size(), at)));
  }
  return out;
}

void Reader::for_each_message(const std::function<bool(const MessageView&)>& f) {
  Bytes records;
  for (const ChunkIndex& index : summary_.chunk_indexes) {
    const Bytes bytes = read_at(index.chunk_start_offset, index.chunk_length);
    std::size_t at = 0;
    const Chunk chunk = parse_chunk(next_record(bytes.data(), bytes.size(), at));
    decompress(chunk.compression, chunk.records, chunk.uncompressed_size, records);
    if (chunk.uncompressed_crc != 0 && crc32(records.data(), records.size()) != chunk.uncompressed_crc) {
      throw FormatError(path_ + ": bad chunk CRC at offset " + std::to_string(index.chunk_start_offset));
    }
    std::vector<MessageView> messages;
    at = 0;
    while (at < records.size()) {
      const RecordView r = next_record(records.data(), records.size(), at);
      if (r.op != Op::message) continue;
      MessageView m;
      m.fields = parse_message(r, m.data, m.size);
      const auto channel = summary_.channels.find(m.fields.channel_id);
      if (channel == summary_.channels.end()) {
        throw FormatError(path_ + ": a message of channel " + std::to_string(m.fields.channel_id) +
                          ", which the summary does not list");
      }
      m.channel = &channel->second;
      messages.push_back(m);
    }
    std::stable_sort(messages.begin(), messages.end(),
                     [](const MessageView& a, const MessageView& b) { return a.fields.log_time < b.fields.log_time; });
    for (const MessageView& m : messages) {
      if (!f(m)) return;
    }
  }
}

StreamReader::StreamReader(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  if (fseeko(file_, 0, SEEK_END) != 0) throw std::runtime_error("cannot read " + path + ": " + std::strerror(errno));
  file_size_ = static_cast<std::uint64_t>(ftello(file_));
  std::uint8_t magic[sizeof kMagic];
  if (std::fseek(file_, 0, SEEK_SET) != 0 || std::fread(magic, 1, sizeof magic, file_) != sizeof magic ||
      !std::equal(kMagic, kMagic + 8, magic)) {
    throw FormatError(path + ": not an MCAP file (no magic)");
  }
  at_ = sizeof kMagic;
  Bytes record;
  if (read_record(record) != nullptr || static_cast<Op>(record[0]) != Op::header)
    throw FormatError(path + ": no Header record after the magic");
  std::size_t at = 0;
  header_ = parse_header(next_record(record.data(), record.size(), at));
  at_ += record.size();
}

const char* StreamReader::read_record(Bytes& record) {
  if (file_size_ - at_ < 9) return at_ == file_size_ ? "the file ends" : "a record header cut short";
  record.resize(9);
  if (fseeko(file_, static_cast<off_t>(at_), SEEK_SET) != 0 || std::fread(record.data(), 1, 9, file_) != 9)
    throw std::runtime_error("cannot read " + path_ + ": " + std::strerror(errno));
  std::uint64_t length = 0;
  for (int i = 8; i >= 1; --i) length = (length << 8) | record[static_cast<std::size_t>(i)];
  if (length > file_size_ - at_ - 9) return "a record cut short";
  record.resize(9 + static_cast<std::size_t>(length));
  if (std::fread(record.data() + 9, 1, static_cast<std::size_t>(length), file_) != length)
    throw std::runtime_error("cannot read " + path_ + ": " + std::strerror(errno));
  return nullptr;
}

StreamReader::~StreamReader() {
  if (file_ != nullptr) std::fclose(file_);
}

StreamEnd StreamReader::for_each_message(const std::function<bool(const MessageView&)>& f) {
  return for_each_chunk([&](const ChunkView& c) {
    for (const MessageView& m : c.messages)
      if (!f(m)) return false;
    return true;
  });
}

StreamEnd StreamReader::for_each_chunk(const std::function<bool(const ChunkView&)>& g) {
  StreamEnd end;
  const auto cut = [&](const std::string& why) {
    end.cut = why + " at offset " + std::to_string(at_);
    end.read_bytes = at_;
    return end;
  };
  Bytes record, records;
  Chunk chunk;
  ChunkView view;
  while (true) {
    if (const char* why = read_record(record)) return cut(why);
    // The messages of this record (a chunk's, or one outside chunks): handed out once all of them check.
    view = ChunkView{};
    try {
      std::size_t at = 0;
      const RecordView r = next_record(record.data(), record.size(), at);
      const auto meet = [&](const RecordView& x) {
        if (x.op == Op::schema) {
          Schema s = parse_schema(x);
          schemas_[s.id] = std::move(s);
          view.defines = true;
        } else if (x.op == Op::channel) {
          Channel c = parse_channel(x);
          channels_[c.id] = std::move(c);
          view.defines = true;
        } else if (x.op == Op::message) {
          MessageView v;
          v.fields = parse_message(x, v.data, v.size);
          const auto channel = channels_.find(v.fields.channel_id);
          if (channel == channels_.end())
            throw FormatError("a message of channel " + std::to_string(v.fields.channel_id) + " before that channel");
          v.channel = &channel->second;
          view.messages.push_back(v);
        }
      };
      if (r.op == Op::data_end || r.op == Op::footer) {
        end.complete = true;
        end.read_bytes = at_;
        return end;
      }
      if (r.op == Op::chunk) {
        chunk = parse_chunk(r);
        decompress(chunk.compression, chunk.records, chunk.uncompressed_size, records);
        if (chunk.uncompressed_crc != 0 && crc32(records.data(), records.size()) != chunk.uncompressed_crc)
          return cut("a chunk whose CRC does not check");
        std::size_t in = 0;
        while (in < records.size()) meet(next_record(records.data(), records.size(), in));
        view.chunk = &chunk;
        view.records = &records;
      } else {
        meet(r);
      }
    } catch (const FormatError& e) {
      return cut(std::string("a record that does not parse (") + e.what() + ")");
    }
    at_ += record.size();
    end.messages += view.messages.size();
    if ((view.chunk != nullptr || !view.messages.empty()) && !g(view)) {
      end.read_bytes = at_;
      return end;
    }
  }
}

void RecordingReader::open(const std::string& path) {
  path_ = path;
  std::string why;
  try {
    indexed_.open(path);
    summary_ = indexed_.summary();
    whole_ = true;
    return;
  } catch (const FormatError& e) {
    why = e.what();  // no summary: read it from the start
  }
  StreamReader stream(path);
  summary_ = Summary{};
  summary_.header = stream.header();
  Statistics& st = summary_.statistics;
  const StreamEnd end = stream.for_each_message([&](const MessageView& m) {
    st.message_start_time =
        st.message_count == 0 ? m.fields.log_time : std::min(st.message_start_time, m.fields.log_time);
    st.message_end_time = std::max(st.message_end_time, m.fields.log_time);
    ++st.message_count;
    ++st.channel_message_counts[m.fields.channel_id];
    return true;
  });
  summary_.schemas = stream.schemas();
  summary_.channels = stream.channels();
  st.schema_count = static_cast<std::uint16_t>(summary_.schemas.size());
  st.channel_count = static_cast<std::uint32_t>(summary_.channels.size());
  summary_.has_statistics = true;
  cut_ = why + "; read from the start: " + (end.complete ? "whole" : end.cut);
}

void RecordingReader::for_each_message(const std::function<bool(const MessageView&)>& f) {
  if (whole_) return indexed_.for_each_message(f);
  StreamReader stream(path_);
  stream.for_each_message(f);
}

std::vector<Metadata> RecordingReader::metadata(const std::string& name) {
  return whole_ ? indexed_.metadata(name) : std::vector<Metadata>{};
}

std::vector<Attachment> RecordingReader::attachments(const std::string& name) {
  return whole_ ? indexed_.attachments(name) : std::vector<Attachment>{};
}

}  // namespace mrlc::mcap
