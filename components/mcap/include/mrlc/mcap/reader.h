// mrlc::mcap::Reader: reads an MCAP file through its summary section (as the writer of writer.h makes it,
// or any writer that writes a summary with chunk indexes): schemas, channels, statistics, metadata and
// attachments without reading the messages; then the messages chunk by chunk, in log-time order.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "mrlc/mcap/records.h"

namespace mrlc::mcap {

struct Summary {
  Header header;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  bool has_statistics = false;
  Statistics statistics;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<AttachmentIndex> attachment_indexes;
  std::vector<MetadataIndex> metadata_indexes;
};

/// One message as the reader hands it out: its data points into the reader's buffer, valid in the callback.
struct MessageView {
  MessageFields fields;
  const Channel* channel = nullptr;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

class Reader {
 public:
  Reader() = default;
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Opens `path` and reads its header, footer and summary section (checking the summary CRC). Throws
  /// std::runtime_error if it cannot be read, FormatError if it is not a complete MCAP file with a summary
  /// (an interrupted recording has none).
  void open(const std::string& path);
  const Summary& summary() const { return summary_; }
  /// The file's Metadata records of that name (via the metadata indexes), in file order.
  std::vector<Metadata> metadata(const std::string& name);
  /// The Attachment records of that name, in file order (CRCs checked).
  std::vector<Attachment> attachments(const std::string& name);
  /// Every message, chunk by chunk in the chunk indexes' start-time order, each chunk's messages sorted
  /// by log time (stable); chunk CRCs are checked. `f` returns false to stop.
  void for_each_message(const std::function<bool(const MessageView&)>& f);

 private:
  Bytes read_at(std::uint64_t offset, std::uint64_t size);

  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t file_size_ = 0;
  Summary summary_;
};

}  // namespace mrlc::mcap
