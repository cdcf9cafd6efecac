#include "run_recording.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <system_error>

namespace mrlc::logger {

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
  return r;
}

}  // namespace mrlc::logger
