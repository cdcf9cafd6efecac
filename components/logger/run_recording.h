// run.mcap: the logger's recording of every topic of the robot it reads (recording.mcap: true), beside the
// CSV files, in the format Foxglove Studio and the MCAP tools open (mrlc_mcap, the project's own writer).
//
//   one schema per type       encoding omgidl, the text of idl/mrlc.idl (embedded at build time: the file the
//                             type support is generated from), named as the type (mrlc::msg::PlantTrace)
//   one channel per topic     mrlc/robot<R>/plant_trace, ..., status/<role>; message encoding cdr; metadata:
//                             the type name and the QoS of the topic's writer profile (dds.*, as
//                             mrlc_topic record writes them, so that mrlc_topic play republishes it)
//   one message per sample    its serialized CDR payload (encapsulation header first), as the logger's
//                             callback received it; publish time the writer's source timestamp, log time
//                             the reception time (non-decreasing), sequence the writer's sequence number
//   a resumed run             first the messages of the trials before the resume, copied from the earlier
//                             part's recording (carry_over), then those of the trials run again
//   at the end                a Metadata record "mrlc_logger" (per topic the messages written and the
//                             samples lost, gaps in the writers' sequence numbers; the logger's received
//                             counts; what was carried over), the summary section (statistics, chunk indexes)
//
// The chunk in progress is written out (flush) before every trial the logger writes to steps.csv: a
// SIGKILL leaves a file without summary section whose chunks hold every sample of the trials already in
// steps.csv; McapStreamReader reads it up to the cut.
//
// Thread-safe: Fast DDS calls add() from its threads, the main thread flush() and close(); one mutex
// around the Writer (which is not). A write error (a full disk) gives up the recording, never the run:
// the run's CSV files do not depend on it; the error is in metadata.yaml's mcap block.
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "mrlc/config.h"
#include "mrlc/mcap/sequence_gaps.h"
#include "mrlc/mcap/writer.h"

namespace mrlc {

/// The recorded topics, one channel each, in this order.
enum class McapChannel : std::size_t {
  kPlantTrace,
  kForceTrace,
  kFeedforward,
  kSummary,
  kControl,
  kStatusPlant,
  kStatusServo,
  kStatusForceSensor,
  kStatusLearner,
};
constexpr std::size_t kMcapChannels = 9;

/// What run.mcap holds, for metadata.yaml.
struct McapReport {
  std::string file;         ///< "run.mcap"
  std::string compression;  ///< "zstd"
  std::string status;       ///< "closed", "open" (still being written), "failed: ..."
  std::uint64_t bytes = 0;  ///< the file's size
  std::uint32_t chunks = 0;
  /// Per topic leaf (plant_trace, status/plant): the messages written, and the samples lost (gaps in its
  /// writers' sequence numbers: 0 on every topic the run paces by the logger).
  struct Topic {
    std::string leaf;
    std::uint64_t messages = 0;
    std::uint64_t lost = 0;
  };
  std::vector<Topic> topics;
  /// A resumed run: the messages of its earlier trials, copied from the earlier part's recording.
  struct CarriedOver {
    std::string from;  ///< "run.until-trial-3.mcap"; "" if nothing was carried over
    std::uint32_t before_trial = 0;
    std::uint64_t messages = 0;
    std::string note;  ///< "" if that file was read to its end; else where and why it stopped
  };
  CarriedOver carried_over;
};

/// The MCAP compression of the configuration's recording.mcap_compression.
mcap::Compression mcap_compression(RecordingConfig::Compression c);

class RunRecording {
 public:
  /// One channel's topic and type, and its writer's QoS (channel metadata).
  struct ChannelSpec {
    std::string leaf;       ///< "plant_trace", "status/plant"
    std::string topic;      ///< "mrlc/robot0/plant_trace"
    std::string type_name;  ///< "mrlc::msg::PlantTrace"
    mcap::StringMap metadata;
  };

  /// Creates `path` (truncating it) with the schemas and channels of `channels` (in McapChannel order).
  RunRecording(std::filesystem::path path, const std::vector<ChannelSpec>& channels,
               mcap::Compression compression = mcap::Compression::zstd);
  ~RunRecording();
  RunRecording(const RunRecording&) = delete;
  RunRecording& operator=(const RunRecording&) = delete;

  /// A resumed run, before any sample is added: copies every message of `earlier` (the recording of the
  /// run's earlier part, closed or cut short by a crash) whose trial comes before `first_trial`, on the
  /// channel of its topic, with its times and sequence number; the trials from `first_trial` on are run
  /// again and recorded anew. So run.mcap holds the whole run. A message of a topic or type not recorded
  /// here, or that does not decode, is left out and counted in the note. Never throws: an earlier part that
  /// cannot be read is said in the note (and logged), the recording goes on without it.
  void carry_over(const std::filesystem::path& earlier, std::uint32_t first_trial);

  /// One received sample, serialized again by its type support (Fast DDS serializes a @final type in plain
  /// CDR the same way each time: the bytes that travelled).
  template <class PubSubT>
  void add(McapChannel channel, const typename PubSubT::type& sample, const eprosima::fastdds::dds::SampleInfo& info) {
    PubSubT type;
    auto* data = const_cast<typename PubSubT::type*>(&sample);  // serialize() takes void*; it only reads
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(data)());
    if (!type.serialize(data, &payload)) return failed_to_serialize(channel);
    add_serialized(channel, payload.data, payload.length, info);
  }
  /// The serialized payload of one sample (encapsulation header first).
  void add_serialized(McapChannel channel, const void* data, std::size_t size,
                      const eprosima::fastdds::dds::SampleInfo& info);

  /// Writes the chunk in progress out and flushes the file (main thread, after a trial is written).
  void flush();
  /// The Metadata record `kMetadataName` (the messages per topic, and `extra`), the summary, the footer.
  /// Call once no callback adds any more (the readers gone). Never throws: an error is in report().
  void close(const mcap::StringMap& extra);

  /// Messages written per channel so far.
  std::array<std::uint64_t, kMcapChannels> counts() const;
  McapReport report() const;
  const std::vector<ChannelSpec>& channels() const { return specs_; }

  static constexpr const char* kFileName = "run.mcap";
  static constexpr const char* kMetadataName = "mrlc_logger";

 private:
  void failed_to_serialize(McapChannel channel);
  void give_up(const std::string& what);  // mutex held

  std::filesystem::path path_;
  std::vector<ChannelSpec> specs_;
  std::string compression_;
  mutable std::mutex mutex_;
  mcap::Writer writer_;
  std::array<std::uint16_t, kMcapChannels> ids_{};
  std::array<std::uint64_t, kMcapChannels> counts_{};
  std::array<mcap::SequenceGaps, kMcapChannels> gaps_;
  std::uint64_t last_log_time_ = 0;
  McapReport::CarriedOver carried_;
  std::string status_ = "open";
  bool writing_ = true;  // false once closed or given up
};

/// The text of idl/mrlc.idl, as built (mrlc_idl_text.cc, generated by CMake).
extern const char* const kMrlcIdlText;

}  // namespace mrlc
