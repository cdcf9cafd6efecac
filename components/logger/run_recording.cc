#include "run_recording.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <system_error>

#include "mrlc/mcap/reader.h"

namespace mrlc {

namespace {

std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

}  // namespace

mcap::Compression mcap_compression(RecordingConfig::Compression c) {
  switch (c) {
    case RecordingConfig::Compression::kLz4:
      return mcap::Compression::lz4;
    case RecordingConfig::Compression::kNone:
      return mcap::Compression::none;
    case RecordingConfig::Compression::kZstd:
      break;
  }
  return mcap::Compression::zstd;
}

RunRecording::RunRecording(std::filesystem::path path, const std::vector<ChannelSpec>& channels,
                           mcap::Compression compression)
    : path_(std::move(path)), specs_(channels), compression_(mcap::compression_name(compression)) {
  if (specs_.size() != kMcapChannels) throw std::logic_error("run.mcap: wrong number of channels");
  mcap::WriterOptions options;
  options.compression = compression;
  options.library = "mrlc_logger";
  writer_.open(path_.string(), options);  // throws: the logger then refuses to start
  for (std::size_t c = 0; c < kMcapChannels; ++c) {
    const ChannelSpec& spec = specs_[c];
    const std::uint16_t schema = writer_.add_schema(spec.type_name, "omgidl", kMrlcIdlText);
    ids_[c] = writer_.add_channel(schema, spec.topic, "cdr", spec.metadata);
  }
  writer_.flush();  // the header, schemas and channels on disk from the start
}

RunRecording::~RunRecording() { close({}); }

void RunRecording::add_serialized(McapChannel channel, const void* data, std::size_t size,
                                  const eprosima::fastdds::dds::SampleInfo& info) {
  const auto c = static_cast<std::size_t>(channel);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!writing_) return;
  // Reception time, kept increasing so that log-time order is the order the samples came in.
  last_log_time_ = std::max(last_log_time_ + 1, now_ns());
  const std::int64_t source = info.source_timestamp.to_ns();
  const std::uint64_t publish = source > 0 ? static_cast<std::uint64_t>(source) : last_log_time_;
  const std::int64_t sequence = info.sample_identity.sequence_number().to64long();
  const auto& guid = info.sample_identity.writer_guid();
  std::string writer(reinterpret_cast<const char*>(guid.guidPrefix.value), sizeof(guid.guidPrefix.value));
  writer.append(reinterpret_cast<const char*>(guid.entityId.value), sizeof(guid.entityId.value));
  gaps_[c].add(writer, sequence);
  try {
    writer_.add_message(ids_[c], static_cast<std::uint32_t>(sequence), last_log_time_, publish, data, size);
    ++counts_[c];
  } catch (const std::exception& e) {
    give_up(e.what());
  }
}

namespace {

/// The trial of a sample as the MRLC types serialize it: every struct starts with uint32 robot_id, uint32
/// trial (idl/mrlc.idl), after the 4-byte encapsulation header of plain CDR, big- or little-endian.
std::optional<std::uint32_t> trial_of(const std::uint8_t* data, std::size_t size) {
  if (size < 12 || data[0] != 0x00 || data[1] > 0x01) return std::nullopt;
  const bool little = data[1] == 0x01;
  std::uint32_t trial = 0;
  for (int i = 0; i < 4; ++i) {
    const std::uint8_t byte = data[8 + (little ? 3 - i : i)];
    trial = (trial << 8) | byte;
  }
  return trial;
}

}  // namespace

void RunRecording::carry_over(const std::filesystem::path& earlier, std::uint32_t first_trial) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!writing_) return;
  carried_ = McapReport::CarriedOver{earlier.filename().string(), first_trial, 0, ""};
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t left_out = 0, chunks_copied = 0;
  std::string write_error;
  std::array<std::uint32_t, kMcapChannels> last_sequence{};
  std::array<int, kMcapChannels> part{};  // a new writer (an earlier resume) restarts its sequence numbers
  const std::string our_compression = compression_ == "none" ? "" : compression_;
  try {
    mcap::StreamReader reader(earlier.string());
    // What becomes of each message: its channel here, or kMcapChannels if it is left out or run again.
    std::vector<std::size_t> target;
    const mcap::StreamEnd end = reader.for_each_chunk([&](const mcap::StreamReader::ChunkView& view) {
      target.clear();
      bool as_it_is = view.chunk != nullptr && !view.defines && view.chunk->compression == our_compression;
      for (const mcap::MessageView& m : view.messages) {
        std::size_t c = 0;
        while (c < kMcapChannels && specs_[c].topic != m.channel->topic) ++c;
        const auto schema = reader.schemas().find(m.channel->schema_id);
        const auto trial = trial_of(m.data, m.size);
        if (c == kMcapChannels || m.channel->message_encoding != "cdr" || schema == reader.schemas().end() ||
            schema->second.name != specs_[c].type_name || !trial) {
          ++left_out;
          c = kMcapChannels;
        } else if (*trial >= first_trial) {
          c = kMcapChannels;  // run again after the resume
        }
        as_it_is = as_it_is && c != kMcapChannels && ids_[c] == m.fields.channel_id;
        target.push_back(c);
      }
      try {
        // A chunk whose every message is carried, on the same channel ids and compression, is copied as it
        // is: no recompression (a long run's earlier part is hundreds of MB, and the roles wait for READY).
        if (as_it_is && !view.messages.empty()) {
          writer_.copy_chunk(*view.chunk, *view.records);
          ++chunks_copied;
        }
        for (std::size_t i = 0; i < view.messages.size(); ++i) {
          const std::size_t c = target[i];
          if (c == kMcapChannels) continue;
          const mcap::MessageView& m = view.messages[i];
          if (m.fields.sequence <= last_sequence[c]) ++part[c];
          last_sequence[c] = m.fields.sequence;
          gaps_[c].add("carried over, part " + std::to_string(part[c]), m.fields.sequence);
          last_log_time_ = std::max(last_log_time_, m.fields.log_time);
          if (!as_it_is)
            writer_.add_message(ids_[c], m.fields.sequence, m.fields.log_time, m.fields.publish_time, m.data, m.size);
          ++counts_[c];
          ++carried_.messages;
        }
      } catch (const std::exception& e) {
        write_error = e.what();
        return false;
      }
      return true;
    });
    if (!end.complete && write_error.empty()) carried_.note = "read up to the cut: " + end.cut;
  } catch (const std::exception& e) {  // the earlier file: not MCAP, or a read error
    carried_.note = std::string("not readable: ") + e.what();
  }
  if (write_error.empty()) {
    try {
      writer_.flush();
    } catch (const std::exception& e) {
      write_error = e.what();
    }
  }
  if (!write_error.empty()) {  // a full disk: the recording is given up, as for a sample
    give_up(write_error);
    carried_.note = "failed: " + write_error;
    return;
  }
  if (left_out != 0)
    carried_.note += (carried_.note.empty() ? "" : "; ") + std::to_string(left_out) +
                     " messages of other topics or types, or that do not decode, left out";
  // A file read whole is the normal case; anything else (the cut a crash leaves included) is worth a look.
  spdlog::log(carried_.note.empty() ? spdlog::level::info : spdlog::level::warn,
              "{}: {} messages of trials 0-{} carried over from {} in {:.3f} s ({} chunks copied as they were){}",
              path_.string(), carried_.messages, first_trial == 0 ? 0 : first_trial - 1, carried_.from,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), chunks_copied,
              carried_.note.empty() ? "" : " (" + carried_.note + ")");
}

void RunRecording::failed_to_serialize(McapChannel channel) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (writing_) give_up("a sample of " + specs_[static_cast<std::size_t>(channel)].topic + " did not serialize");
}

void RunRecording::flush() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!writing_) return;
  try {
    writer_.flush();
  } catch (const std::exception& e) {
    give_up(e.what());
  }
}

void RunRecording::close(const mcap::StringMap& extra) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!writing_) return;
  writing_ = false;
  try {
    mcap::StringMap metadata = extra;
    for (std::size_t c = 0; c < kMcapChannels; ++c) {
      metadata["messages." + specs_[c].topic] = std::to_string(counts_[c]);
      metadata["lost." + specs_[c].topic] = std::to_string(gaps_[c].lost());
      if (gaps_[c].lost() != 0)
        spdlog::warn("{}: {} samples of {} lost (gaps in its writers' sequence numbers)", path_.string(),
                     gaps_[c].lost(), specs_[c].topic);
    }
    if (!carried_.from.empty()) {
      metadata["carried_over.from"] = carried_.from;
      metadata["carried_over.before_trial"] = std::to_string(carried_.before_trial);
      metadata["carried_over.messages"] = std::to_string(carried_.messages);
      if (!carried_.note.empty()) metadata["carried_over.note"] = carried_.note;
    }
    writer_.add_metadata(kMetadataName, metadata);
    writer_.close();
    status_ = "closed";
  } catch (const std::exception& e) {
    status_ = std::string("failed: ") + e.what();
    spdlog::error("{} not completed: {}", path_.string(), e.what());
  }
}

void RunRecording::give_up(const std::string& what) {
  writing_ = false;
  status_ = "failed: " + what;
  spdlog::error("{}: recording given up ({}); the run goes on, its CSV files are not affected", path_.string(), what);
}

std::array<std::uint64_t, kMcapChannels> RunRecording::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

McapReport RunRecording::report() const {
  std::lock_guard<std::mutex> lock(mutex_);
  McapReport r;
  r.file = path_.filename().string();
  r.compression = compression_;
  r.status = status_;
  std::error_code error;
  const auto size = std::filesystem::file_size(path_, error);
  r.bytes = error ? 0 : static_cast<std::uint64_t>(size);
  r.chunks = writer_.stats().chunks;
  for (std::size_t c = 0; c < kMcapChannels; ++c) r.topics.push_back({specs_[c].leaf, counts_[c], gaps_[c].lost()});
  r.carried_over = carried_;
  return r;
}

}  // namespace mrlc
