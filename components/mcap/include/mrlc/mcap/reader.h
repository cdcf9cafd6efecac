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

/// Where a read from the start stopped.
struct StreamEnd {
  bool complete = false;         ///< it reached Data End: the file was closed
  std::uint64_t messages = 0;    ///< messages of the records handed out
  std::uint64_t read_bytes = 0;  ///< the whole records read (a cut file: where the cut is)
  std::string cut;               ///< why it stopped before Data End ("" if complete or `f` stopped it)
};

/// Reads an MCAP file from its start, record by record, as a recording cut short by a crash can only be read
/// (it has no summary): schemas and channels as they come, in chunks or out of them, then the messages of
/// each chunk whose CRC checks, in file order. It stops, without throwing, at the first record the end of the
/// file cuts or that does not check: every message before it is handed out, none after.
class StreamReader {
 public:
  /// Opens `path` and reads its magic and Header; throws std::runtime_error if it cannot be read, FormatError
  /// if it is not MCAP.
  explicit StreamReader(const std::string& path);
  ~StreamReader();
  StreamReader(const StreamReader&) = delete;
  StreamReader& operator=(const StreamReader&) = delete;

  const Header& header() const { return header_; }
  /// Every message up to Data End or the cut; `f` returns false to stop. Call once (or for_each_chunk).
  StreamEnd for_each_message(const std::function<bool(const MessageView&)>& f);

  /// One chunk as read: its record as in the file (records compressed), its records uncompressed (CRC
  /// checked), whether it holds Schema or Channel records, and its messages. chunk is null for a message
  /// outside chunks (some writers write them so).
  struct ChunkView {
    const Chunk* chunk = nullptr;
    const Bytes* records = nullptr;
    bool defines = false;  ///< holds Schema or Channel records
    std::vector<MessageView> messages;
  };
  /// Every chunk up to Data End or the cut; `g` returns false to stop. Call once (or for_each_message).
  StreamEnd for_each_chunk(const std::function<bool(const ChunkView&)>& g);
  /// The schemas and channels met so far.
  const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }

 private:
  /// The whole record at at_ (opcode, length, content) into `record`; else why not ("a record cut short").
  const char* read_record(Bytes& record);

  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t file_size_ = 0;
  std::uint64_t at_ = 0;  // the start of the next record
  Header header_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
};

/// A recording, closed or cut short: through its summary section when it has one (Reader), else from its
/// start up to the cut (StreamReader), with the summary rebuilt from that read: header, schemas, channels and
/// statistics (messages, per channel, start and end times); no chunk indexes, metadata or attachments.
class RecordingReader {
 public:
  /// Throws std::runtime_error if `path` cannot be read, FormatError if it is not MCAP at all.
  void open(const std::string& path);
  const Summary& summary() const { return summary_; }
  /// Why the file has no summary ("" if it has one): "no trailing magic ...; read up to the cut: ...".
  const std::string& cut() const { return cut_; }
  /// Every message (as Reader's, or StreamReader's up to the cut); may be called again.
  void for_each_message(const std::function<bool(const MessageView&)>& f);
  /// None in a file cut short.
  std::vector<Metadata> metadata(const std::string& name);
  std::vector<Attachment> attachments(const std::string& name);

 private:
  std::string path_;
  Reader indexed_;
  bool whole_ = false;
  std::string cut_;
  Summary summary_;
};

}  // namespace mrlc::mcap
