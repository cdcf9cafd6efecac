// mrlc_topic: the topics of any Fast DDS domain, like `ros2 topic`: list, echo, hz, info; record to MCAP and
// play a recording back (record.cc).
//
// It joins the domain with one participant that only reads (no writer of its own), learns the topics
// and their endpoints from discovery, and the types from the TypeObjects the writers announce: it links
// no generated type support, so it reads any Fast DDS topic whose writers send a TypeObject.
//
// Exit status: 0 done (or stopped by SIGINT/SIGTERM), 1 no such topic after the discovery time or a type
// it cannot decode, 2 bad command line.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/types/DynamicData.h>
#include <fastrtps/types/DynamicDataFactory.h>
#include <fastrtps/types/DynamicPubSubType.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "discovery.h"
#include "dynamic_value.h"
#include "mrlc/dds/roles.h"
#include "mrlc/dds/security.h"
#include "mrlc/stop.h"
#include "opaque_type.h"
#include "rate_stats.h"
#include "type_text.h"
#include "value.h"

#include "record.h"
#include "serve.h"
#include "session.h"

namespace {

using namespace mrlc::topic_tool;
namespace fdds = eprosima::fastdds::dds;
namespace types = eprosima::fastrtps::types;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------------------
// list

std::string plural(std::size_t n, const char* word) { return std::to_string(n) + " " + word + (n == 1 ? "" : "s"); }

int run_list(const Options& o) {
  DiscoveryListener listener;
  Session session(o, listener);
  const DiscoverySnapshot snapshot = discover(listener, o.discovery_s, [](const DiscoverySnapshot&) { return false; });
  if (snapshot.topics().empty() && o.keystore.empty())
    std::cerr << "mrlc_topic: no topic on domain " << o.domain << ". " << kSecuredHint << '\n';
  for (const std::string& topic : snapshot.topics()) {
    const std::vector<EndpointInfo> endpoints = snapshot.endpoints_of(topic);
    const std::size_t writers = static_cast<std::size_t>(
        std::count_if(endpoints.begin(), endpoints.end(), [](const EndpointInfo& e) { return e.is_writer; }));
    if (o.json) {
      Value line = Value::map();
      line.fields.emplace_back("topic", Value::of_text(topic));
      line.fields.emplace_back("type", Value::of_text(type_name_of(endpoints)));
      Value writer_list = Value::list(), reader_list = Value::list();
      for (const EndpointInfo& e : endpoints) {
        Value endpoint = Value::map();
        const auto p = snapshot.participants.find(e.participant_prefix);
        const bool known = p != snapshot.participants.end();
        endpoint.fields.emplace_back("participant", Value::of_text(known ? p->second.name : ""));
        endpoint.fields.emplace_back("host", Value::of_text(known ? p->second.host : "?"));
        endpoint.fields.emplace_back("pid", Value::of_text(known ? p->second.pid : ""));
        endpoint.fields.emplace_back("guid", Value::of_text(e.guid));
        (e.is_writer ? writer_list : reader_list).items.push_back(std::move(endpoint));
      }
      line.fields.emplace_back("writers", std::move(writer_list));
      line.fields.emplace_back("readers", std::move(reader_list));
      std::cout << mrlc::topic_tool::to_json(line) << '\n';
      continue;
    }
    std::cout << topic << "  [" << type_name_of(endpoints) << "]  " << plural(writers, "writer") << ", "
              << plural(endpoints.size() - writers, "reader") << '\n';
    for (const EndpointInfo& e : endpoints) {
      std::cout << "    " << (e.is_writer ? "writer  " : "reader  ") << snapshot.describe(e) << '\n';
    }
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------------
// info

std::string seconds_text(double s) {
  if (std::isinf(s)) return "infinite";
  char text[32];
  std::snprintf(text, sizeof text, "%g s", s);
  return text;
}

void print_qos(const EndpointInfo& e) {
  static const char* const durability[] = {"VOLATILE", "TRANSIENT_LOCAL", "TRANSIENT", "PERSISTENT"};
  static const char* const liveliness[] = {"AUTOMATIC", "MANUAL_BY_PARTICIPANT", "MANUAL_BY_TOPIC"};
  static const char* const data_sharing[] = {"?", "AUTO", "ON", "OFF"};
  const auto& q = e.qos;
  std::cout << "      reliability: " << (q.reliable ? "RELIABLE" : "BEST_EFFORT");
  if (e.is_writer && q.reliable) std::cout << ", max_blocking_time " << seconds_text(q.max_blocking_time_s);
  std::cout << "\n      durability: " << (q.durability >= 0 && q.durability <= 3 ? durability[q.durability] : "?")
            << "\n      ownership: " << (q.exclusive_ownership ? "EXCLUSIVE" : "SHARED");
  if (e.is_writer && q.exclusive_ownership) std::cout << ", strength " << q.ownership_strength;
  std::cout << "\n      liveliness: " << (q.liveliness >= 0 && q.liveliness <= 2 ? liveliness[q.liveliness] : "?")
            << ", lease " << seconds_text(q.liveliness_lease_s) << "\n      deadline: " << seconds_text(q.deadline_s);
  if (e.is_writer) std::cout << "\n      lifespan: " << seconds_text(q.lifespan_s);
  std::cout << "\n      partitions: ";
  if (q.partitions.empty()) std::cout << "(default)";
  for (std::size_t i = 0; i < q.partitions.size(); ++i) std::cout << (i ? ", " : "") << '"' << q.partitions[i] << '"';
  if (e.is_writer) {
    std::cout << "\n      data_sharing: "
              << (q.data_sharing >= 1 && q.data_sharing <= 3 ? data_sharing[q.data_sharing] : "?")
              << "\n      publish_mode: " << (q.asynchronous_publish ? "ASYNCHRONOUS" : "SYNCHRONOUS");
  }
  if (q.disable_positive_acks) std::cout << "\n      disable_positive_acks: true";
  std::cout << "\n      key: " << (e.keyed ? "keyed" : "none")
            << "\n      history: not announced by discovery (a local setting of the endpoint)\n";
}

int run_info(const Options& o) {
  DiscoveryListener listener;
  Session session(o, listener);
  const DiscoverySnapshot snapshot = discover(listener, o.discovery_s, [](const DiscoverySnapshot&) { return false; });
  const std::vector<EndpointInfo> endpoints = require_topic(snapshot, o);
  const std::string type_name = type_name_of(endpoints);
  const std::optional<types::TypeObject> type_object = listener.type_object(type_name);
  const mrlc::topic_tool::TypeDescription type =
      mrlc::topic_tool::describe_type(type_name, type_object ? &*type_object : nullptr);

  std::cout << "topic: " << o.topic << "\ntype: " << type_name << "\n\n" << type.idl;
  if (!type.unresolved_members.empty()) {
    std::cout << "// the type of";
    for (const std::string& m : type.unresolved_members) std::cout << ' ' << m;
    std::cout << " is announced only by its hash (the writers send no TypeInformation): echo prints the "
              << type.first_unresolved << " members before it only; hz works.\n";
  }
  const std::size_t writers = static_cast<std::size_t>(
      std::count_if(endpoints.begin(), endpoints.end(), [](const EndpointInfo& e) { return e.is_writer; }));
  std::cout << "\nwriters: " << writers << "\n";
  for (const EndpointInfo& e : endpoints) {
    if (!e.is_writer) continue;
    std::cout << "  - " << snapshot.describe(e) << "  guid " << e.guid << '\n';
    print_qos(e);
  }
  std::cout << "readers: " << endpoints.size() - writers << "\n";
  for (const EndpointInfo& e : endpoints) {
    if (e.is_writer) continue;
    std::cout << "  - " << snapshot.describe(e) << "  guid " << e.guid << '\n';
    print_qos(e);
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------------
// echo

class EchoListener final : public fdds::DataReaderListener {
 public:
  EchoListener(types::DynamicType_ptr type, std::vector<mrlc::topic_tool::Filter> filters, bool json,
               std::uint64_t count)
      : type_(std::move(type)),
        filters_(std::move(filters)),
        json_(json),
        count_(count),
        data_(types::DynamicDataFactory::get_instance()->create_data(type_)) {}
  ~EchoListener() override { types::DynamicDataFactory::get_instance()->delete_data(data_); }
  EchoListener(const EchoListener&) = delete;
  EchoListener& operator=(const EchoListener&) = delete;

  void on_data_available(fdds::DataReader* reader) override {
    std::lock_guard<std::mutex> lock(mutex_);
    fdds::SampleInfo info;
    while (!done_ && reader->take_next_sample(data_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const Value sample = mrlc::topic_tool::to_value(*data_, type_);
      bool wanted = true;
      for (const auto& f : filters_) wanted = wanted && mrlc::topic_tool::matches(sample, f);
      if (!wanted) continue;
      const std::string text =
          json_ ? mrlc::topic_tool::to_json(sample) + "\n" : "---\n" + mrlc::topic_tool::to_yaml(sample);
      std::fwrite(text.data(), 1, text.size(), stdout);
      if (count_ != 0 && ++printed_ >= count_) {
        done_ = true;
        request_stop();
      }
    }
    std::fflush(stdout);  // a pipe sees the samples as they come, one write per batch
  }

 private:
  std::mutex mutex_;
  types::DynamicType_ptr type_;
  std::vector<mrlc::topic_tool::Filter> filters_;
  bool json_;
  std::uint64_t count_;
  std::uint64_t printed_ = 0;
  bool done_ = false;
  types::DynamicData* data_;
};

int run_echo(const Options& o) {
  std::vector<mrlc::topic_tool::Filter> filters;
  for (const std::string& text : o.filters) {
    const auto filter = mrlc::topic_tool::parse_filter(text);
    if (!filter) fail(2, "--filter wants FIELD=VALUE, got '" + text + "'");
    filters.push_back(*filter);
  }
  DiscoveryListener listener;
  Session session(o, listener);
  // Ready once a writer and the type Fast DDS built from its TypeObject are both known.
  const DiscoverySnapshot snapshot = discover(listener, o.discovery_s, [&](const DiscoverySnapshot& s) {
    const auto endpoints = s.endpoints_of(o.topic);
    return has_writer(s, o.topic) && listener.dynamic_type(type_name_of(endpoints));
  });
  const std::vector<EndpointInfo> endpoints = require_topic(snapshot, o);
  if (!has_writer(snapshot, o.topic)) {
    say_waiting_for_writer(snapshot, endpoints, o);
  }
  const std::string type_name = type_name_of(endpoints);
  const std::optional<types::TypeObject> type_object = listener.type_object(type_name);
  const mrlc::topic_tool::TypeDescription description =
      mrlc::topic_tool::describe_type(type_name, type_object ? &*type_object : nullptr);
  if (!type_object) {
    fail(kExitNotFound, "the endpoints of '" + o.topic + "' announce no TypeObject for '" + type_name +
                            "': its samples cannot be decoded (hz works)");
  }
  types::DynamicType_ptr type = listener.dynamic_type(type_name);
  if (!type) fail(kExitNotFound, "Fast DDS could not build type '" + type_name + "' from its TypeObject");
  if (!description.unresolved_members.empty()) {
    // Decode the members before the first unknown one; their layout does not depend on what follows.
    const std::vector<std::string> leading(
        description.member_names.begin(),
        description.member_names.begin() + static_cast<std::ptrdiff_t>(description.first_unresolved));
    type = mrlc::topic_tool::leading_members(type, leading);
    std::string names;
    for (const std::string& m : description.unresolved_members) names += " " + m;
    if (!type) {
      fail(kExitNotFound, "cannot decode '" + type_name + "': the type of" + names +
                              " is announced only by its TypeObject hash (the writers send no TypeInformation); "
                              "`mrlc_topic info` shows the rest, `hz` works");
    }
    std::cerr << "mrlc_topic: '" << type_name << "': the type of" << names
              << " is announced only by its TypeObject hash (the writers send no TypeInformation): printing the "
              << leading.size() << " members before '" << description.member_names[description.first_unresolved]
              << "' only" << std::endl;
  }

  EchoListener echo(type, filters, o.json, o.count);
  auto* support = new types::DynamicPubSubType(type);
  support->auto_fill_type_object(false);  // announce no type of our own: matching compares names only
  support->auto_fill_type_information(false);
  const ReaderSetup setup = reader_setup(endpoints, o.echo_reader);
  session.create_reader(o.topic, fdds::TypeSupport(support), setup.qos, setup.partitions, &echo);
  wait_for_stop_until(Clock::time_point::max());
  session.delete_reader();
  return 0;
}

// ---------------------------------------------------------------------------------------------------
// hz

class RateListener final : public fdds::DataReaderListener {
 public:
  RateListener(std::size_t window, std::uint64_t count, bool source_time)
      : rates_(window), count_(count), source_time_(source_time) {}

  void on_data_available(fdds::DataReader* reader) override {
    std::lock_guard<std::mutex> lock(mutex_);
    fdds::SampleInfo info;
    while (!done_ && reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      // The local monotonic clock as the sample is taken. Fast DDS's reception_timestamp is not
      // monotonic: a repaired (resent) sample is delivered in order but stamped later (periods < 0).
      // --source-time measures the writer's own pace instead.
      rates_.add(source_time_ ? static_cast<double>(info.source_timestamp.to_ns()) * 1e-9
                              : std::chrono::duration<double>(Clock::now().time_since_epoch()).count());
      if (count_ != 0 && ++received_ >= count_) {
        done_ = true;
        request_stop();
      }
    }
  }

  std::optional<mrlc::topic_tool::RateStats> stats() {
    std::lock_guard<std::mutex> lock(mutex_);
    return rates_.stats();
  }

 private:
  std::mutex mutex_;
  mrlc::topic_tool::RateWindow rates_;
  std::uint64_t count_;
  bool source_time_;
  std::uint64_t received_ = 0;
  bool done_ = false;
  mrlc::topic_tool::OpaqueSample sample_;
};

std::string period_text(double s) {
  char text[32];
  if (s < 1e-3) {
    std::snprintf(text, sizeof text, "%.1f us", s * 1e6);
  } else if (s < 1.0) {
    std::snprintf(text, sizeof text, "%.3f ms", s * 1e3);
  } else {
    std::snprintf(text, sizeof text, "%.3f s", s);
  }
  return text;
}

void print_rate(const std::optional<mrlc::topic_tool::RateStats>& s, bool json) {
  if (json) {
    Value line = Value::map();
    line.fields.emplace_back("samples", Value::of_uint(s ? s->samples_total : 0));
    line.fields.emplace_back("window", Value::of_uint(s ? s->window : 0));
    if (s) {
      line.fields.emplace_back("rate_Hz", Value::of_real(s->mean_rate_Hz));
      line.fields.emplace_back("period_mean_s", Value::of_real(s->mean_period_s));
      line.fields.emplace_back("period_stddev_s", Value::of_real(s->stddev_period_s));
      line.fields.emplace_back("period_min_s", Value::of_real(s->min_period_s));
      line.fields.emplace_back("period_max_s", Value::of_real(s->max_period_s));
    }
    std::cout << mrlc::topic_tool::to_json(line) << std::endl;
    return;
  }
  if (!s) {
    std::cout << "no samples yet" << std::endl;
    return;
  }
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.3f", s->mean_rate_Hz);
  std::cout << "average rate: " << rate << " Hz  period mean " << period_text(s->mean_period_s) << ", stddev "
            << period_text(s->stddev_period_s) << ", min " << period_text(s->min_period_s) << ", max "
            << period_text(s->max_period_s) << "  (window " << s->window << ", " << s->samples_total << " samples)"
            << std::endl;
}

int run_hz(const Options& o) {
  DiscoveryListener listener;
  Session session(o, listener);
  const DiscoverySnapshot snapshot =
      discover(listener, o.discovery_s, [&](const DiscoverySnapshot& s) { return has_writer(s, o.topic); });
  const std::vector<EndpointInfo> endpoints = require_topic(snapshot, o);
  if (!has_writer(snapshot, o.topic)) {
    say_waiting_for_writer(snapshot, endpoints, o);
  }

  RateListener rates(o.window, o.count, o.source_time);
  const ReaderSetup setup = reader_setup(endpoints, o.hz_reader);
  session.create_reader(
      o.topic, fdds::TypeSupport(new mrlc::topic_tool::OpaqueType(type_name_of(endpoints), endpoints.front().keyed)),
      setup.qos, setup.partitions, &rates);
  const auto start = Clock::now();
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.period_s));
  const auto end =
      o.duration_s > 0.0
          ? start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.duration_s))
          : Clock::time_point::max();
  auto next_print = start + period;
  for (;;) {
    if (wait_for_stop_until(std::min(next_print, end)) || Clock::now() >= end) break;
    print_rate(rates.stats(), o.json);
    next_print += period;
  }
  session.delete_reader();
  print_rate(rates.stats(), o.json);  // the whole run's figures, last
  return 0;
}

// ---------------------------------------------------------------------------------------------------

void quiet_fast_dds_log(bool verbose) {
  // Fast DDS logs to stdout by default, which would mix with the samples.
  fdds::Log::ClearConsumers();
  fdds::Log::RegisterConsumer(std::make_unique<fdds::StdoutErrConsumer>());
  fdds::Log::SetVerbosity(verbose ? fdds::Log::Kind::Warning : fdds::Log::Kind::Error);
  // The members guard_against_unknown_sequence_elements() leaves out are reported by describe_type().
  if (!verbose) fdds::Log::SetCategoryFilter(std::regex("^(?!DYN_TYPES$)"));
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "The topics of a Fast DDS domain: list them, print their samples (echo), measure their rate (hz), "
      "show their type and QoS (info). Types are learnt from the TypeObjects the writers announce. "
      "Joins the domain as a reader; only play writes."};
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();
  app.add_option("--domain", o.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--discovery-s", o.discovery_s, "how long to wait for discovery, s")->check(CLI::PositiveNumber);
  app.add_option("--profiles", o.profiles,
                 "Fast DDS XML profiles file: its default participant profile (e.g. discovery servers) is used")
      ->check(CLI::ExistingFile);
  app.add_option("--transport", o.transport,
                 "builtin (Fast DDS's: shared memory and UDPv4) or udp (UDPv4 only: when crashed participants "
                 "left shared memory broken)")
      ->check(CLI::IsMember({"udp", "builtin"}));
  app.add_option("--keystore", o.keystore,
                 "DDS Security: join a secured domain as the keystore's observer (enclaves/observer: reads every "
                 "topic, writes none)")
      ->check(CLI::ExistingDirectory);
  app.add_flag("--verbose", o.verbose, "Fast DDS warnings too");
  app.fallthrough();

  const std::vector<std::string> reliability{"auto", "reliable", "best_effort"};
  const std::vector<std::string> durability{"auto", "volatile", "transient_local"};
  auto add_reader_options = [&](CLI::App* sub, ReaderChoice& choice) {
    sub->add_option("--reliability", choice.reliability, "reader reliability; auto: as the writers offer")
        ->check(CLI::IsMember(reliability));
    sub->add_option("--durability", choice.durability, "reader durability; auto: as the writers offer")
        ->check(CLI::IsMember(durability));
    sub->add_option("--depth", choice.depth, "reader history depth (keep last)")->check(CLI::Range(1, 100000));
  };

  CLI::App* list = app.add_subcommand("list", "every topic with its type, writers, readers and their hosts");
  list->add_flag("--json", o.json, "one JSON object per topic and line");

  CLI::App* echo = app.add_subcommand("echo", "print the samples of a topic");
  echo->add_option("topic", o.topic, "topic name")->required();
  echo->add_flag("--json", o.json, "one JSON object per sample and line (default: YAML documents)");
  echo->add_option("--filter", o.filters, "only samples whose FIELD (dotted: x.0) equals VALUE: FIELD=VALUE");
  echo->add_option("--count", o.count, "exit 0 after N samples (0: never)")->check(CLI::NonNegativeNumber);
  add_reader_options(echo, o.echo_reader);

  CLI::App* hz = app.add_subcommand("hz", "the rate of a topic and the jitter of its period");
  hz->add_option("topic", o.topic, "topic name")->required();
  hz->add_option("--count", o.count, "exit 0 after N samples (0: never)")->check(CLI::NonNegativeNumber);
  hz->add_option("--duration", o.duration_s, "exit 0 after S seconds (0: never)")->check(CLI::NonNegativeNumber);
  hz->add_option("--window", o.window, "periods the figures are computed over")->check(CLI::PositiveNumber);
  hz->add_option("--period-s", o.period_s, "print every S seconds")->check(CLI::PositiveNumber);
  hz->add_flag("--json", o.json, "one JSON object per report and line");
  hz->add_flag("--source-time", o.source_time, "periods between the writers' source timestamps, not arrivals");
  add_reader_options(hz, o.hz_reader);

  CLI::App* info = app.add_subcommand("info",
                                      "the type definition of a topic and the QoS of its endpoints; "
                                      "or, given FILE.mcap, the recording's topics, counts and drops");
  info->add_option("topic", o.topic, "topic name, or a recording FILE.mcap")->required();
  info->add_flag("--json", o.json, "FILE.mcap: one JSON object");

  mrlc::topic_tool::RecordOptions record_options;
  CLI::App* record = app.add_subcommand("record",
                                        "write every sample of the matched topics to an MCAP file "
                                        "(Foxglove Studio, PlotJuggler, mrlc_topic play read it)");
  record->add_option("--topics", record_options.patterns, "topic patterns (shell globs: 'mrlc/robot0/*')")
      ->expected(1, -1);
  record->add_option("--out", record_options.out, "the MCAP file to write");
  record->add_option("--duration", record_options.duration_s, "stop after S seconds (0: at SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  record->add_option("--compression", record_options.compression, "chunk compression")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  record
      ->add_option("--idl", record_options.idl_files,
                   "IDL file(s) declaring the types whose writers announce no complete TypeObject (enum members, "
                   "other vendors): their schema")
      ->check(CLI::ExistingFile);
  record->add_option("--progress-s", record_options.progress_s, "a progress report every S seconds (0: none)")
      ->check(CLI::NonNegativeNumber);

  mrlc::topic_tool::PlayOptions play_options;
  CLI::App* play = app.add_subcommand("play",
                                      "publish the samples of an MCAP recording again, with their types "
                                      "and QoS, at the recorded timing scaled by --rate");
  play->add_option("file", play_options.file, "the recording")->required()->check(CLI::ExistingFile);
  play->add_option("--rate", play_options.rate, "speed factor (2: twice as fast; 0: as fast as possible)")
      ->check(CLI::NonNegativeNumber);
  play->add_option("--topics", play_options.patterns, "only these topic patterns (shell globs)")->expected(1, -1);
  play->add_flag("--loop", play_options.loop, "start again at the end, until SIGINT/SIGTERM");
  play->add_option("--match-timeout-s", play_options.match_timeout_s,
                   "wait up to S seconds for a subscriber on every topic before the first sample, and (at least "
                   "2 s) for the reliable ones to acknowledge every sample at the end")
      ->check(CLI::NonNegativeNumber);

  mrlc::topic_tool::ServeOptions serve_options;
  std::vector<std::string> launcher_ignored;
  double launcher_pause_tolerance_s = 0.0;
  CLI::App* serve = app.add_subcommand("serve",
                                       "a live view in Foxglove: a WebSocket server (foxglove.websocket.v1) that "
                                       "advertises every mrlc/* topic and streams the samples its clients "
                                       "subscribe to; read-only");
  serve->add_option("--port", serve_options.port, "TCP port")->check(CLI::Range(1, 65535));
  serve->add_option("--address", serve_options.address,
                    "IP address to listen on (default: this host only; 0.0.0.0: every interface)");
  serve
      ->add_option("--client-queue-bytes", serve_options.client_queue_bytes,
                   "bytes a client may have waiting; what comes beyond is dropped for it, and counted")
      ->check(CLI::Range(std::size_t{1024}, std::size_t{1} << 30));
  serve
      ->add_option("--socket-buffer-bytes", serve_options.socket_send_buffer_bytes,
                   "SO_SNDBUF of each client's socket (0: the system's; Linux grows it to MiBs for a stalled client)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{1} << 30));
  serve->add_option("--max-clients", serve_options.max_clients, "clients at once; more are refused")
      ->check(CLI::Range(std::size_t{1}, std::size_t{256}));
  serve->add_option("--status-period-s", serve_options.status_period_s, "how often drops are reported")
      ->check(CLI::Range(0.1, 3600.0));
  // As a deployment's role, mrlc_launch appends its common arguments: --robot-id chooses the topics, the
  // rest (configuration, run directory, log level, role name) do not concern a reader of the domain.
  serve->add_option("--robot-id", serve_options.robot_id, "only mrlc/robot<R>/* (as a deployment's role)")
      ->check(CLI::Range(0, 1000));
  for (const char* name : {"--config", "--set", "--run-dir", "--log-level", "--role"}) {
    serve->add_option(name, launcher_ignored, "given by mrlc_launch to its roles; ignored")->group("mrlc_launch");
  }
  serve->add_option("--pause-tolerance-s", launcher_pause_tolerance_s, "given by mrlc_launch; ignored")
      ->group("mrlc_launch");

  app.footer(
      "Exit status: 0 done or interrupted, 1 unknown topic after the discovery time or an undecodable "
      "type, 2 bad command line.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  start_signal_thread();
  quiet_fast_dds_log(o.verbose);
  mrlc::topic_tool::guard_against_unknown_sequence_elements();
  if (list->parsed()) return run_list(o);
  if (echo->parsed()) return run_echo(o);
  if (hz->parsed()) return run_hz(o);
  if (record->parsed()) return mrlc::topic_tool::run_record(o, record_options);
  if (play->parsed()) return mrlc::topic_tool::run_play(o, play_options);
  if (serve->parsed()) {
    // As a role of a secured or UDP-only deployment: what mrlc_launch tells every role, unless said here.
    if (const char* keystore = mrlc::environment::value(mrlc::environment::kKeystore); o.keystore.empty() && keystore)
      o.keystore = keystore;
    if (const char* transport = mrlc::environment::value(mrlc::environment::kTransport);
        transport && std::string(transport) == "udp" && app.get_option("--transport")->count() == 0)
      o.transport = "udp";
    return mrlc::topic_tool::run_serve(o, serve_options);
  }
  if (o.topic.size() > 5 && o.topic.compare(o.topic.size() - 5, 5, ".mcap") == 0) {
    return mrlc::topic_tool::run_file_info(o.topic, o.json);
  }
  return run_info(o);
}
