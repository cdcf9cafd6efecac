#include "record.h"

#include <fnmatch.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastrtps/types/TypeObject.h>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "mrlc/mcap/reader.h"
#include "mrlc/mcap/sequence_gaps.h"
#include "mrlc/mcap/writer.h"
#include "raw_type.h"
#include "type_text.h"
#include "value.h"

namespace mrlc::topic_tool {

std::optional<std::string> idl_declaring(const std::vector<std::pair<std::string, std::string>>& idl_files,
                                         const std::string& type_name) {
  const std::size_t at = type_name.rfind("::");
  const std::string leaf = at == std::string::npos ? type_name : type_name.substr(at + 2);
  for (const auto& [path, text] : idl_files) {
    std::size_t from = 0;
    while ((from = text.find("struct " + leaf, from)) != std::string::npos) {
      const std::size_t end = from + 7 + leaf.size();
      if (end >= text.size() || !(std::isalnum(static_cast<unsigned char>(text[end])) || text[end] == '_')) return text;
      from = end;
    }
  }
  return std::nullopt;
}

namespace {

namespace mcap = mrlc::mcap;
using SystemClock = std::chrono::system_clock;

bool matches_any(const std::string& topic, const std::vector<std::string>& patterns) {
  for (const std::string& p : patterns) {
    if (fnmatch(p.c_str(), topic.c_str(), 0) == 0) return true;
  }
  return false;
}

std::string seconds_value(double s) {
  if (std::isinf(s) || s > 1e9) return "infinite";
  std::ostringstream out;
  out << s;
  return out.str();
}

std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(SystemClock::now().time_since_epoch()).count());
}

std::string bytes_text(std::uint64_t b) {
  char text[32];
  if (b < 10 * 1024)
    std::snprintf(text, sizeof text, "%llu B", static_cast<unsigned long long>(b));
  else if (b < 10 * 1024 * 1024)
    std::snprintf(text, sizeof text, "%.1f KiB", static_cast<double>(b) / 1024.0);
  else
    std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(b) / (1024.0 * 1024.0));
  return text;
}

// The writer's QoS as channel metadata ("dds.*" keys), from what its discovery data announced; play reads it back.
mcap::StringMap channel_metadata(const std::string& type_name, const std::vector<EndpointInfo>& endpoints) {
  static const char* const durability[] = {"VOLATILE", "TRANSIENT_LOCAL", "TRANSIENT", "PERSISTENT"};
  static const char* const liveliness[] = {"AUTOMATIC", "MANUAL_BY_PARTICIPANT", "MANUAL_BY_TOPIC"};
  mcap::StringMap m;
  m["dds.type_name"] = type_name;
  std::size_t writers = 0;
  const EndpointInfo* first = nullptr;
  for (const EndpointInfo& e : endpoints) {
    if (!e.is_writer) continue;
    ++writers;
    if (first == nullptr) first = &e;
  }
  m["dds.writers"] = std::to_string(writers);
  if (first == nullptr) return m;
  const AnnouncedQos& q = first->qos;
  m["dds.reliability"] = q.reliable ? "RELIABLE" : "BEST_EFFORT";
  if (q.reliable) m["dds.max_blocking_time_s"] = seconds_value(q.max_blocking_time_s);
  m["dds.durability"] = q.durability >= 0 && q.durability <= 3 ? durability[q.durability] : "VOLATILE";
  m["dds.ownership"] = q.exclusive_ownership ? "EXCLUSIVE" : "SHARED";
  if (q.exclusive_ownership) m["dds.ownership_strength"] = std::to_string(q.ownership_strength);
  m["dds.liveliness"] = q.liveliness >= 0 && q.liveliness <= 2 ? liveliness[q.liveliness] : "AUTOMATIC";
  m["dds.liveliness_lease_s"] = seconds_value(q.liveliness_lease_s);
  m["dds.deadline_s"] = seconds_value(q.deadline_s);
  m["dds.lifespan_s"] = seconds_value(q.lifespan_s);
  std::string partitions;
  for (const std::string& p : q.partitions) partitions += (partitions.empty() ? "" : ",") + p;
  m["dds.partitions"] = partitions;
  m["dds.keyed"] = first->keyed ? "true" : "false";
  return m;
}

/// CDR of the complete TypeIdentifier then the TypeObject: the attachment play announces again.
std::string type_object_bytes(const eprosima::fastrtps::types::TypeIdentifier& id,
                              const eprosima::fastrtps::types::TypeObject& object) {
  const std::size_t size = eprosima::fastrtps::types::TypeIdentifier::getCdrSerializedSize(id) +
                           eprosima::fastrtps::types::TypeObject::getCdrSerializedSize(object) + 64;
  std::vector<char> buffer(size);
  eprosima::fastcdr::FastBuffer fast(buffer.data(), buffer.size());
  eprosima::fastcdr::Cdr cdr(fast, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS, eprosima::fastcdr::Cdr::DDS_CDR);
  id.serialize(cdr);
  object.serialize(cdr);
  return std::string(buffer.data(), cdr.getSerializedDataLength());
}

bool read_type_object(const std::string& bytes, eprosima::fastrtps::types::TypeIdentifier& id,
                      eprosima::fastrtps::types::TypeObject& object) {
  std::vector<char> buffer(bytes.begin(), bytes.end());
  eprosima::fastcdr::FastBuffer fast(buffer.data(), buffer.size());
  eprosima::fastcdr::Cdr cdr(fast, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS, eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    id.deserialize(cdr);
    object.deserialize(cdr);
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------------
// record

/// What one recorded topic has received.
struct TopicCounts {
  std::uint64_t samples = 0;
  std::uint64_t bytes = 0;
  mcap::SequenceGaps gaps;  ///< per writer GUID
};

/// The MCAP file, shared by every topic's listener (Fast DDS calls them from its own threads).
class Recording {
 public:
  explicit Recording(mcap::Writer& writer) : writer_(writer) {}

  std::uint16_t add_channel(const std::string& topic, std::uint16_t schema, const mcap::StringMap& metadata) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::uint16_t id = writer_.add_channel(schema, topic, "cdr", metadata);
    topics_[id];
    names_[id] = topic;
    return id;
  }

  void add(std::uint16_t channel, const RawSample& sample, const eprosima::fastdds::dds::SampleInfo& info) {
    std::lock_guard<std::mutex> lock(mutex_);
    // Reception time: our clock as the sample is taken, kept non-decreasing so that the file's log-time
    // order is the order the samples were received in (Fast DDS's reception_timestamp is not monotonic).
    last_log_time_ = std::max(last_log_time_ + 1, now_ns());
    const std::int64_t source = info.source_timestamp.to_ns();
    const std::uint64_t publish = source > 0 ? static_cast<std::uint64_t>(source) : last_log_time_;
    const std::int64_t sequence = info.sample_identity.sequence_number().to64long();
    std::ostringstream guid;
    guid << info.sample_identity.writer_guid();
    TopicCounts& counts = topics_[channel];
    counts.gaps.add(guid.str(), sequence);
    ++counts.samples;
    counts.bytes += sample.bytes.size();
    try {
      writer_.add_message(channel, static_cast<std::uint32_t>(sequence), last_log_time_, publish, sample.bytes.data(),
                          sample.bytes.size());
    } catch (const std::exception& e) {
      if (error_.empty()) error_ = e.what();
      mrlc::component::request_stop();
    }
  }

  std::map<std::uint16_t, TopicCounts> counts() {
    std::lock_guard<std::mutex> lock(mutex_);
    return topics_;
  }
  const std::map<std::uint16_t, std::string>& names() const { return names_; }
  std::uint64_t file_bytes() {
    std::lock_guard<std::mutex> lock(mutex_);
    return writer_.stats().file_bytes;
  }
  std::string error() {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
  }
  std::mutex& mutex() { return mutex_; }

 private:
  std::mutex mutex_;
  mcap::Writer& writer_;
  std::map<std::uint16_t, TopicCounts> topics_;
  std::map<std::uint16_t, std::string> names_;
  std::uint64_t last_log_time_ = 0;
  std::string error_;
};

class RecordListener final : public eprosima::fastdds::dds::DataReaderListener {
 public:
  RecordListener(Recording& recording, std::uint16_t channel, std::string topic)
      : recording_(recording), channel_(channel), topic_(std::move(topic)) {}
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) recording_.add(channel_, sample_, info);
    }
  }
  /// "mrlc_topic: matched TOPIC (N writers)" each time a writer matches: from then on every sample it sends
  /// is recorded (a volatile writer's earlier ones are not). A run started only after that line misses
  /// nothing (tests/mcap/recording_test.sh holds its run until then).
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
    if (status.current_count_change <= 0) return;
    std::cerr << ("mrlc_topic: matched " + topic_ + " (" + std::to_string(status.current_count) + " writer" +
                  (status.current_count == 1 ? ")\n" : "s)\n"))
              << std::flush;
  }

 private:
  Recording& recording_;
  std::uint16_t channel_;
  std::string topic_;
  RawSample sample_;
};

/// The MCAP writer's options of --compression; exits 2 on another value.
mcap::WriterOptions writer_options(const RecordOptions& r) {
  mcap::WriterOptions options;
  if (!mcap::parse_compression(r.compression, options.compression)) {
    fail(2, "--compression wants none, lz4 or zstd, got '" + r.compression + "'");
  }
  options.library = "mrlc_topic record";
  return options;
}

/// Every --idl file as (path, text); exits 2 on one that cannot be read.
std::vector<std::pair<std::string, std::string>> read_idl_files(const RecordOptions& r) {
  std::vector<std::pair<std::string, std::string>> idl_files;
  for (const std::string& path : r.idl_files) {
    std::ifstream in(path);
    if (!in) fail(2, "cannot read --idl " + path);
    std::ostringstream text;
    text << in.rdbuf();
    idl_files.emplace_back(path, text.str());
  }
  return idl_files;
}

/// One recording: the participant, the MCAP file, a reader per recorded topic. The members are declared in
/// the order they are made in, as the locals of one function were: the participant after the discovery
/// listener it calls, so that it is destroyed before it.
class Recorder {
 public:
  Recorder(const Options& o, const RecordOptions& r)
      : o_(o),
        r_(r),
        writer_options_(writer_options(r)),
        idl_files_(read_idl_files(r)),
        session_(o, listener_),
        recording_(writer_) {
    try {
      writer_.open(r.out, writer_options_);
    } catch (const std::exception& e) {
      fail(1, e.what());
    }
    start_ = Clock::now();
    start_ns_ = now_ns();
  }

  /// Records until SIGINT/SIGTERM or --duration, a progress report every --progress seconds.
  void record_until_stopped() {
    const auto end =
        r_.duration_s > 0.0
            ? start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(r_.duration_s))
            : Clock::time_point::max();
    const auto progress_period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(r_.progress_s));
    auto next_progress = r_.progress_s > 0.0 ? start_ + progress_period : Clock::time_point::max();
    std::cerr << "mrlc_topic: recording domain " << o_.domain << " to " << r_.out << " (" << r_.compression << ")"
              << std::endl;
    for (;;) {
      start_new_topics();
      attach_type_objects();
      const auto now = Clock::now();
      if (stop_requested() || now >= end) break;
      if (r_.progress_s > 0.0 && now >= next_progress) {
        print_progress(false);
        next_progress += progress_period;
      }
      wait_for_stop_until(std::min({end, now + std::chrono::milliseconds(100), next_progress}));
    }
    attach_type_objects();  // those that came during the last period
    session_.delete_reader();
  }

  /// Ends the file: the counts of every topic as its metadata record, then the summary; the final report.
  /// Exits 1 when the file could not be written whole.
  void finish() {
    const auto counts = recording_.counts();
    const std::string error = recording_.error();
    mcap::StringMap metadata;
    metadata["domain"] = std::to_string(o_.domain);
    metadata["start_time_ns"] = std::to_string(start_ns_);
    metadata["duration_s"] = std::to_string(std::chrono::duration<double>(Clock::now() - start_).count());
    for (const auto& [channel, c] : counts) {
      const std::string& topic = recording_.names().at(channel);
      metadata["samples." + topic] = std::to_string(c.samples);
      metadata["lost." + topic] = std::to_string(c.gaps.lost());
      metadata["writers." + topic] = std::to_string(c.gaps.writers());
      metadata["sent_before_first." + topic] = std::to_string(c.gaps.before_first());
    }
    try {
      std::lock_guard<std::mutex> lock(recording_.mutex());
      writer_.add_metadata(kRecordingMetadata, metadata);
      writer_.close();
    } catch (const std::exception& e) {
      fail(1, e.what());
    }
    if (r_.progress_s >= 0.0) print_progress(true);
    if (!error.empty()) fail(1, error);
    if (recorded_.empty()) {
      std::cerr << "mrlc_topic: no topic matched on domain " << o_.domain << " (" << kSecuredHint << ")\n";
    }
  }

 private:
  /// Starts a reader for every matching topic with a writer, as soon as its type is known (or, without a
  /// TypeObject, after the discovery time: then its schema comes from --idl, or it has none).
  void start_new_topics() {
    const auto type_wait = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.discovery_s));
    const DiscoverySnapshot snapshot = listener_.snapshot();
    for (const std::string& topic : snapshot.topics()) {
      if (recorded_.count(topic) || !matches_any(topic, r_.patterns) || !has_writer(snapshot, topic)) continue;
      const std::vector<EndpointInfo> endpoints = snapshot.endpoints_of(topic);
      const std::string type_name = type_name_of(endpoints);
      const std::optional<types::TypeObject> type_object = listener_.type_object(type_name);
      const TypeDescription description = describe_type(type_name, type_object ? &*type_object : nullptr);
      const bool complete = type_object && description.is_struct && description.unresolved_members.empty();
      const auto seen = first_seen_.emplace(topic, Clock::now()).first->second;
      // A type that --idl declares is recorded at once: waiting for its TypeObject (which Fast DDS 2.9 sends
      // on request, late under load, and never complete for a struct with an enum such as TrialControl) would
      // miss the first samples. Another waits for its TypeObject, at most the discovery time.
      const auto idl = complete ? std::nullopt : idl_declaring(idl_files_, type_name);
      if (!complete && !idl && Clock::now() - seen < type_wait) continue;
      std::uint16_t schema = 0;
      std::string schema_from;
      {
        std::lock_guard<std::mutex> lock(recording_.mutex());
        if (complete) {
          schema = writer_.add_schema(type_name, "omgidl", description.idl);
          schema_from = "TypeObject";
        } else if (idl) {
          schema = writer_.add_schema(type_name, "omgidl", *idl);
          schema_from = "--idl";
        }
      }
      const std::uint16_t channel = recording_.add_channel(topic, schema, channel_metadata(type_name, endpoints));
      recorded_[topic] = channel;
      recorded_types_.insert(type_name);
      std::cerr << "mrlc_topic: recording " << topic << " [" << type_name << "], schema "
                << (schema != 0 ? "from " + schema_from
                                : std::string("none (no complete TypeObject; give its IDL with --idl FILE)"))
                << std::endl;
      listeners_.push_back(std::make_unique<RecordListener>(recording_, channel, topic));
      const ReaderSetup setup = reader_setup(endpoints, ReaderChoice{"auto", "auto", 5000});
      session_.create_reader(topic, fdds::TypeSupport(new RawType(type_name, 1024)), setup.qos, setup.partitions,
                             listeners_.back().get());
    }
  }

  /// Attaches the TypeObject of every recorded type once it has come: play announces the types with them.
  void attach_type_objects() {
    for (const std::string& type_name : recorded_types_) {
      if (type_objects_attached_.count(type_name)) continue;
      const std::optional<types::TypeObject> type_object = listener_.type_object(type_name);
      const auto id = type_object ? listener_.type_identifier(type_name) : std::nullopt;
      if (!id) continue;
      std::lock_guard<std::mutex> lock(recording_.mutex());
      writer_.add_attachment(kTypeObjectAttachmentPrefix + type_name, "application/x-fastdds-typeobject-cdr", now_ns(),
                             0, type_object_bytes(*id, *type_object));
      type_objects_attached_.insert(type_name);
    }
  }

  /// The size written so far and each topic's samples, bytes and losses, to stderr.
  void print_progress(bool final_line) {
    const auto counts = recording_.counts();
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    std::ostringstream out;
    out << std::fixed << std::setprecision(1) << (final_line ? "recorded " : "recording ") << elapsed << " s, "
        << bytes_text(recording_.file_bytes()) << " written\n";
    for (const auto& [channel, c] : counts) {
      out << "  " << recording_.names().at(channel) << ": " << c.samples << " samples, " << bytes_text(c.bytes);
      if (c.gaps.lost() != 0 || final_line) out << ", " << c.gaps.lost() << " lost";
      if (c.gaps.before_first() != 0) out << " (and " << c.gaps.before_first() << " sent before the first received)";
      out << '\n';
    }
    std::cerr << out.str() << std::flush;
  }

  const Options& o_;
  const RecordOptions& r_;
  // The command line's checks come first (exit 2), before the domain is joined.
  const mcap::WriterOptions writer_options_;
  const std::vector<std::pair<std::string, std::string>> idl_files_;
  DiscoveryListener listener_;
  Session session_;
  mcap::Writer writer_;
  Recording recording_;
  std::vector<std::unique_ptr<RecordListener>> listeners_;
  std::map<std::string, std::uint16_t> recorded_;        // topic -> channel
  std::map<std::string, Clock::time_point> first_seen_;  // topics waiting for their type
  std::set<std::string> type_objects_attached_;
  std::set<std::string> recorded_types_;
  Clock::time_point start_;
  std::uint64_t start_ns_ = 0;
};

}  // namespace

int run_record(const Options& o, const RecordOptions& r) {
  Recorder recorder(o, r);
  recorder.record_until_stopped();
  recorder.finish();
  return 0;
}

// ---------------------------------------------------------------------------------------------------
// play

namespace {

double seconds_of(const mcap::StringMap& m, const std::string& key, double otherwise) {
  const auto it = m.find(key);
  if (it == m.end() || it->second.empty()) return otherwise;
  if (it->second == "infinite") return -1.0;
  return std::strtod(it->second.c_str(), nullptr);
}

eprosima::fastrtps::Duration_t duration_of(double s) {
  if (s < 0.0) return eprosima::fastrtps::c_TimeInfinite;
  return eprosima::fastrtps::Duration_t(s);
}

std::string value_of(const mcap::StringMap& m, const std::string& key, const std::string& otherwise = "") {
  const auto it = m.find(key);
  return it == m.end() ? otherwise : it->second;
}

/// The writer QoS a channel's metadata recorded; history keep-all, so a burst at a high rate loses nothing.
fdds::DataWriterQos writer_qos(const mcap::StringMap& m) {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  const bool reliable = value_of(m, "dds.reliability", "RELIABLE") == "RELIABLE";
  qos.reliability().kind = reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  if (reliable) qos.reliability().max_blocking_time = duration_of(seconds_of(m, "dds.max_blocking_time_s", 0.1));
  const std::string durability = value_of(m, "dds.durability", "VOLATILE");
  qos.durability().kind = durability == "TRANSIENT_LOCAL" ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                          : durability == "TRANSIENT"     ? fdds::TRANSIENT_DURABILITY_QOS
                          : durability == "PERSISTENT"    ? fdds::PERSISTENT_DURABILITY_QOS
                                                          : fdds::VOLATILE_DURABILITY_QOS;
  if (value_of(m, "dds.ownership") == "EXCLUSIVE") {
    qos.ownership().kind = fdds::EXCLUSIVE_OWNERSHIP_QOS;
    qos.ownership_strength().value = static_cast<std::uint32_t>(std::stoul(value_of(m, "dds.ownership_strength", "0")));
  }
  const std::string liveliness = value_of(m, "dds.liveliness", "AUTOMATIC");
  qos.liveliness().kind = liveliness == "MANUAL_BY_PARTICIPANT" ? fdds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS
                          : liveliness == "MANUAL_BY_TOPIC"     ? fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS
                                                                : fdds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = duration_of(seconds_of(m, "dds.liveliness_lease_s", -1.0));
  qos.deadline().period = duration_of(seconds_of(m, "dds.deadline_s", -1.0));
  qos.lifespan().duration = duration_of(seconds_of(m, "dds.lifespan_s", -1.0));
  // Keep every sample until acknowledged: playback faster than recorded must not overwrite what a reader
  // has not yet taken (a reliable reader then paces the writer through max_blocking_time).
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 5000;
  qos.resource_limits().max_samples = 5000;
  qos.resource_limits().max_instances = 1;
  qos.resource_limits().max_samples_per_instance = 5000;
  qos.resource_limits().allocated_samples = 64;
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  qos.data_sharing().off();
  return qos;
}

std::vector<std::string> split_partitions(const std::string& text) {
  std::vector<std::string> out;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, ',')) {
    if (!part.empty()) out.push_back(part);
  }
  return out;
}

struct PlayedChannel {
  fdds::DataWriter* writer = nullptr;
  std::uint64_t sent = 0;
};

}  // namespace

int run_play(const Options& o, const PlayOptions& p) {
  mcap::RecordingReader reader;
  try {
    reader.open(p.file);
  } catch (const std::exception& e) {
    fail(1, e.what());
  }
  if (!reader.cut().empty()) std::cerr << "mrlc_topic: " << p.file << " was cut short (" << reader.cut() << ")\n";
  const mcap::Summary& summary = reader.summary();

  // The largest message per channel, for the writers' preallocation: from the message indexes' spacing
  // would do, but one pass over the messages is simpler and the files are local.
  std::map<std::uint16_t, std::uint32_t> largest;
  reader.for_each_message([&](const mcap::MessageView& m) {
    largest[m.fields.channel_id] = std::max(largest[m.fields.channel_id], static_cast<std::uint32_t>(m.size));
    return true;
  });

  DiscoveryListener listener;
  Session session(o, listener);
  std::map<std::uint16_t, PlayedChannel> played;
  for (const auto& [id, channel] : summary.channels) {
    if (!matches_any(channel.topic, p.patterns) || channel.message_encoding != "cdr") continue;
    std::string type_name = value_of(channel.metadata, "dds.type_name");
    if (type_name.empty()) {
      const auto schema = summary.schemas.find(channel.schema_id);
      if (schema == summary.schemas.end()) {
        std::cerr << "mrlc_topic: " << channel.topic << ": no DDS type name in the recording, not played\n";
        continue;
      }
      type_name = schema->second.name;
    }
    auto* type = new RawType(type_name, largest.count(id) ? largest[id] + 64 : 1024);
    const std::vector<mcap::Attachment> objects = reader.attachments(kTypeObjectAttachmentPrefix + type_name);
    if (!objects.empty()) {
      types::TypeIdentifier identifier;
      types::TypeObject object;
      if (read_type_object(objects.front().data, identifier, object)) type->announce(identifier, object);
    }
    played[id].writer = session.create_writer(channel.topic, fdds::TypeSupport(type), writer_qos(channel.metadata),
                                              split_partitions(value_of(channel.metadata, "dds.partitions")));
    std::cerr << "mrlc_topic: playing " << channel.topic << " [" << type_name << "]" << std::endl;
  }
  if (played.empty()) fail(kExitNotFound, "no channel of " + p.file + " matches the topics given");

  // Wait for the subscribers already there to match, so that they get the first samples too.
  const auto match_deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(p.match_timeout_s));
  for (;;) {
    bool all = true;
    for (auto& [id, c] : played) {
      fdds::PublicationMatchedStatus status;
      c.writer->get_publication_matched_status(status);
      all = all && status.current_count > 0;
    }
    if (all || stop_requested() || Clock::now() >= match_deadline) break;
    wait_for_stop_until(Clock::now() + std::chrono::milliseconds(50));
  }

  RawSample sample;
  std::uint64_t total = 0;
  do {
    std::optional<std::uint64_t> first_log_time;
    const auto wall_start = Clock::now();
    reader.for_each_message([&](const mcap::MessageView& m) {
      const auto c = played.find(m.fields.channel_id);
      if (c == played.end()) return true;
      if (!first_log_time) first_log_time = m.fields.log_time;
      if (p.rate > 0.0) {
        const double offset_s = static_cast<double>(m.fields.log_time - *first_log_time) * 1e-9 / p.rate;
        const auto due =
            wall_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(offset_s));
        if (due > Clock::now() && wait_for_stop_until(due)) return false;
      }
      if (stop_requested()) return false;
      sample.bytes.assign(m.data, m.data + m.size);
      if (c->second.writer->write(&sample)) {
        ++c->second.sent;
        ++total;
      } else {
        std::cerr << "mrlc_topic: " << m.channel->topic << ": a sample could not be written\n";
      }
      return true;
    });
  } while (p.loop && !stop_requested());

  // Let reliable readers acknowledge what was sent before the writers go: what a writer has not delivered
  // when it is deleted is lost to its readers. At least 2 s, and as long as --match-timeout-s: a reader on a
  // loaded machine took longer than 2 s (mrlc_topic echo, 309 of 3605 samples lost at a load average of 5).
  const double ack_wait_s = std::max(2.0, p.match_timeout_s);
  for (auto& [id, c] : played) c.writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(ack_wait_s));
  for (const auto& [id, c] : played) {
    std::cerr << "  " << summary.channels.at(id).topic << ": " << c.sent << " samples sent\n";
  }
  std::cerr << "mrlc_topic: played " << total << " samples from " << p.file << std::endl;
  return 0;
}

// ---------------------------------------------------------------------------------------------------
// info FILE.mcap

int run_file_info(const std::string& file, bool json) {
  mcap::RecordingReader reader;
  try {
    reader.open(file);
  } catch (const std::exception& e) {
    fail(1, e.what());
  }
  const mcap::Summary& s = reader.summary();
  mcap::StringMap recorded;
  for (const mcap::Metadata& m : reader.metadata(kRecordingMetadata)) recorded = m.metadata;
  std::uint64_t compressed = 0, uncompressed = 0;
  std::set<std::string> compressions;
  for (const mcap::ChunkIndex& c : s.chunk_indexes) {
    compressed += c.compressed_size;
    uncompressed += c.uncompressed_size;
    compressions.insert(c.compression.empty() ? "none" : c.compression);
  }
  const double duration_s =
      s.statistics.message_count == 0
          ? 0.0
          : static_cast<double>(s.statistics.message_end_time - s.statistics.message_start_time) * 1e-9;
  auto count_of = [&](std::uint16_t id) {
    const auto it = s.statistics.channel_message_counts.find(id);
    return it == s.statistics.channel_message_counts.end() ? std::uint64_t{0} : it->second;
  };
  auto lost_of = [&](const std::string& topic) { return value_of(recorded, "lost." + topic, "?"); };
  if (json) {
    Value out = Value::map();
    out.fields.emplace_back("file", Value::of_text(file));
    out.fields.emplace_back("library", Value::of_text(s.header.library));
    out.fields.emplace_back("messages", Value::of_uint(s.statistics.message_count));
    out.fields.emplace_back("chunks", Value::of_uint(s.statistics.chunk_count));
    out.fields.emplace_back("duration_s", Value::of_real(duration_s));
    out.fields.emplace_back("start_time_ns", Value::of_uint(s.statistics.message_start_time));
    out.fields.emplace_back("cut", Value::of_text(reader.cut()));
    Value topics = Value::list();
    for (const auto& [id, c] : s.channels) {
      Value t = Value::map();
      t.fields.emplace_back("topic", Value::of_text(c.topic));
      const auto schema = s.schemas.find(c.schema_id);
      t.fields.emplace_back("type", Value::of_text(value_of(c.metadata, "dds.type_name",
                                                            schema == s.schemas.end() ? "" : schema->second.name)));
      t.fields.emplace_back("schema", Value::of_text(schema == s.schemas.end() ? "" : schema->second.encoding));
      t.fields.emplace_back("messages", Value::of_uint(count_of(id)));
      const std::string lost = lost_of(c.topic);
      t.fields.emplace_back("lost", lost == "?" ? Value::of_text("?") : Value::of_uint(std::stoull(lost)));
      topics.items.push_back(std::move(t));
    }
    out.fields.emplace_back("topics", std::move(topics));
    std::cout << to_json(out) << '\n';
    return 0;
  }
  std::cout << "file: " << file << "\nlibrary: " << s.header.library << "\nmessages: " << s.statistics.message_count
            << "\nduration: " << std::fixed << std::setprecision(3) << duration_s << " s\n";
  if (reader.cut().empty()) {
    std::cout << "chunks: " << s.statistics.chunk_count << " (";
    for (const std::string& c : compressions) std::cout << (c == *compressions.begin() ? "" : ", ") << c;
    std::cout << "; " << bytes_text(compressed) << " of " << bytes_text(uncompressed) << ")\n";
  } else {
    std::cout << "cut short: " << reader.cut() << " (the counts are of the messages before the cut)\n";
  }
  if (!recorded.empty()) std::cout << "recorded from domain " << value_of(recorded, "domain", "?") << '\n';
  std::cout << "topics: " << s.channels.size() << '\n';
  for (const auto& [id, c] : s.channels) {
    const auto schema = s.schemas.find(c.schema_id);
    std::cout << "  " << c.topic << "  ["
              << value_of(c.metadata, "dds.type_name", schema == s.schemas.end() ? "?" : schema->second.name) << "]  "
              << count_of(id) << " messages, " << lost_of(c.topic) << " lost, "
              << value_of(c.metadata, "dds.reliability", "?") << ", " << value_of(c.metadata, "dds.durability", "?")
              << (schema == s.schemas.end() ? ", no schema" : "") << '\n';
  }
  return 0;
}

}  // namespace mrlc::topic_tool
