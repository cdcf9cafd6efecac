// The parts of mrlc_topic that every subcommand shares: the command line's options, the reader-only
// participant (Session), discovery polling and the reader QoS that matches the writers found.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "discovery.h"
#include "mrlc/dds/roles.h"
#include "mrlc/dds/security.h"
#include "mrlc/environment.h"
#include "mrlc/stop.h"

namespace mrlc::topic_tool {
namespace fdds = eprosima::fastdds::dds;
namespace types = eprosima::fastrtps::types;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

inline constexpr int kExitNotFound = 1;

// Stop on SIGINT/SIGTERM (mrlc/stop.h), or when a subcommand is done (request_stop).
using mrlc::component::request_stop;
using mrlc::component::start_signal_thread;
using mrlc::component::stop_requested;
using mrlc::component::wait_for_stop_until;

[[noreturn]] inline void fail(int status, const std::string& message) {
  std::cerr << "mrlc_topic: " << message << '\n';
  std::exit(status);
}

// ---------------------------------------------------------------------------------------------------
// Options

struct ReaderChoice {
  std::string reliability = "auto";  // auto | reliable | best_effort
  std::string durability = "auto";   // auto | volatile | transient_local
  int depth = 1000;
};

struct Options {
  int domain = 0;
  std::string profiles;  // Fast DDS XML; its default participant profile replaces Fast DDS's defaults
  std::string transport = "builtin";
  std::string keystore;  // DDS Security: join as the keystore's observer (reads every topic, writes none)
  double discovery_s = 2.0;
  bool verbose = false;
  std::string topic;
  bool json = false;
  std::vector<std::string> filters;
  std::uint64_t count = 0;  // 0: no limit
  double duration_s = 0.0;  // 0: no limit
  std::size_t window = 10000;
  double period_s = 1.0;
  bool source_time = false;
  ReaderChoice echo_reader;
  // Like `ros2 topic hz`: best effort, so a slow tool never makes a reliable writer resend or wait.
  ReaderChoice hz_reader{"best_effort", "volatile", 1000};
};

// ---------------------------------------------------------------------------------------------------
// The participant: reader only.

/// $MRLC_DDS_DISCOVERY_SERVER=IPv4:port[;...]: the domain discovers through Fast DDS Discovery Servers,
/// not multicast. A super client, because a plain client hears only of the topics it uses itself.
inline void use_discovery_server_if_set(fdds::DomainParticipantQos& qos) {
  const char* env = environment::value(environment::kDiscoveryServer);
  if (env == nullptr) return;
  eprosima::fastdds::rtps::RemoteServerList_t servers;
  if (!eprosima::fastdds::rtps::load_environment_server_info(env, servers) || servers.empty()) {
    fail(2, std::string(environment::kDiscoveryServer) + "='" + env +
                "': expected IPv4:port of a Fast DDS Discovery Server");
  }
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::SUPER_CLIENT;
  discovery.m_DiscoveryServers = servers;
}

/// One participant per run, destroyed before the listeners it calls.
class Session {
 public:
  Session(const Options& o, DiscoveryListener& listener) {
    fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
    if (!o.profiles.empty()) {
      // E.g. the deployment's discovery settings (servers, no multicast) in its participant profile.
      if (factory->load_XML_profiles_file(o.profiles) != ReturnCode_t::RETCODE_OK) {
        fail(2, "cannot load Fast DDS profiles '" + o.profiles + "'");
      }
      qos = factory->get_default_participant_qos();
    }
    qos.name("mrlc_topic");
    use_discovery_server_if_set(qos);
    if (o.transport == "udp") {
      // Fast DDS's builtin transports by default: to a writer on the same host, one more reader costs less
      // over shared memory than over UDP (reader_overhead.sh on joint_state, lockstep: x1.08-x1.15 against
      // x1.21-x1.22 of the run's wall time). UDPv4 only shares no memory segment with the writers: a
      // shared-memory port left in a bad state by crashed participants cannot hide them (seen with Fast
      // DDS 2.9 after SIGSEGVs: with the builtin transports a new participant discovered no endpoint).
      qos.transport().use_builtin_transports = false;
      qos.transport().user_transports.clear();
      qos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    }
    if (!o.keystore.empty()) {
      try {
        mrlc::dds::apply_security(mrlc::dds::keystore_files(o.keystore, std::string(mrlc::dds::kObserverRole)), qos);
      } catch (const std::exception& e) {
        fail(2, e.what());
      }
    }
    const int domain = o.domain;
    participant_ =
        factory->create_participant(static_cast<fdds::DomainId_t>(domain), qos, &listener, fdds::StatusMask::none());
    if (participant_ == nullptr)
      fail(kExitNotFound, "cannot join DDS domain " + std::to_string(domain) +
                              (o.keystore.empty() ? std::string()
                                                  : " with the observer identity of " + o.keystore +
                                                        " (refused by DDS Security: expired or not signed by its CA? "
                                                        "--verbose shows Fast DDS's reason)"));
    std::ostringstream prefix;
    prefix << participant_->guid().guidPrefix;
    listener.set_own_prefix(prefix.str());
  }
  ~Session() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// A reader of `topic`, whose type `type` gets registered under its own name (once per name).
  /// `partitions`: those of the writers (a subscriber matches a publisher only if they share one).
  fdds::DataReader* create_reader(const std::string& topic, fdds::TypeSupport type, const fdds::DataReaderQos& qos,
                                  const std::vector<std::string>& partitions, fdds::DataReaderListener* listener) {
    register_once(type);
    fdds::SubscriberQos subscriber_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
    for (const std::string& p : partitions) subscriber_qos.partition().push_back(p.c_str());
    fdds::Subscriber* subscriber = participant_->create_subscriber(subscriber_qos);
    fdds::Topic* t = subscriber == nullptr ? nullptr : topic_of(topic, type.get_type_name());
    fdds::DataReader* reader =
        t == nullptr
            ? nullptr
            : subscriber->create_datareader(
                  t, qos, listener, fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched());
    if (reader == nullptr) fail(kExitNotFound, "cannot create a reader of '" + topic + "'");
    readers_.emplace_back(subscriber, reader);
    return reader;
  }

  /// A writer of `topic` (mrlc_topic play), its type registered once per name, in a publisher of `partitions`.
  fdds::DataWriter* create_writer(const std::string& topic, fdds::TypeSupport type, const fdds::DataWriterQos& qos,
                                  const std::vector<std::string>& partitions) {
    register_once(type);
    fdds::PublisherQos publisher_qos = fdds::PUBLISHER_QOS_DEFAULT;
    for (const std::string& p : partitions) publisher_qos.partition().push_back(p.c_str());
    fdds::Publisher* publisher = participant_->create_publisher(publisher_qos);
    fdds::Topic* t = publisher == nullptr ? nullptr : topic_of(topic, type.get_type_name());
    fdds::DataWriter* writer = t == nullptr ? nullptr : publisher->create_datawriter(t, qos);
    if (writer == nullptr) fail(kExitNotFound, "cannot create a writer of '" + topic + "'");
    writers_.emplace_back(publisher, writer);
    return writer;
  }

  /// Deletes the readers, after which their listeners are called no more.
  void delete_reader() {
    for (auto& [subscriber, reader] : readers_) subscriber->delete_datareader(reader);
    readers_.clear();
  }

 private:
  void register_once(fdds::TypeSupport& type) {
    if (std::find(registered_.begin(), registered_.end(), type.get_type_name()) != registered_.end()) return;
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      fail(kExitNotFound, "cannot register type '" + type.get_type_name() + "'");
    }
    registered_.push_back(type.get_type_name());
  }
  fdds::Topic* topic_of(const std::string& name, const std::string& type_name) {
    if (fdds::TopicDescription* d = participant_->lookup_topicdescription(name)) return dynamic_cast<fdds::Topic*>(d);
    return participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  }

  fdds::DomainParticipant* participant_ = nullptr;
  std::vector<std::string> registered_;
  std::vector<std::pair<fdds::Subscriber*, fdds::DataReader*>> readers_;
  std::vector<std::pair<fdds::Publisher*, fdds::DataWriter*>> writers_;
};

// ---------------------------------------------------------------------------------------------------
// Discovery

/// Polls discovery until `ready` holds or the discovery time passes; the last snapshot either way.
template <class Ready>
DiscoverySnapshot discover(const DiscoveryListener& listener, double discovery_s, Ready ready) {
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(discovery_s));
  for (;;) {
    DiscoverySnapshot snapshot = listener.snapshot();
    if (ready(snapshot) || wait_for_stop_until(std::min(deadline, Clock::now() + std::chrono::milliseconds(50))) ||
        Clock::now() >= deadline) {
      return snapshot;
    }
  }
}

inline bool has_writer(const DiscoverySnapshot& snapshot, const std::string& topic) {
  for (const EndpointInfo& e : snapshot.endpoints) {
    if (e.topic == topic && e.is_writer) return true;
  }
  return false;
}

/// The topic's endpoints; exits 1 naming the topics seen when there are none.
/// What an empty domain may mean.
inline constexpr const char* kSecuredHint =
    "A domain secured with DDS Security shows nothing to a participant without an identity: give the "
    "deployment's keystore, --keystore DIR, to join as its observer.";

inline std::vector<EndpointInfo> require_topic(const DiscoverySnapshot& snapshot, const Options& o) {
  std::vector<EndpointInfo> endpoints = snapshot.endpoints_of(o.topic);
  if (!endpoints.empty()) return endpoints;
  if (stop_requested()) std::exit(0);  // interrupted while discovering: not an error
  std::ostringstream message;
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.1f", o.discovery_s);
  message << "no topic '" << o.topic << "' on domain " << o.domain << " after " << seconds << " s of discovery";
  const std::vector<std::string> topics = snapshot.topics();
  if (topics.empty()) {
    message << " (no topic at all: is anything running on this domain? " << kSecuredHint;
    if (o.transport == "builtin") message << " If its participants crashed before, try --transport udp.";
    message << ")";
  } else {
    message << "; topics seen:";
    for (const std::string& t : topics) message << "\n  " << t;
  }
  fail(kExitNotFound, message.str());
}

/// Says, on stderr, that `topic` has readers but no writer yet, naming the readers' participants and every
/// participant discovered: under DDS Security a participant appears only once its authentication handshake
/// with ours is done, so the list tells which one is still missing.
inline void say_waiting_for_writer(const DiscoverySnapshot& snapshot, const std::vector<EndpointInfo>& endpoints,
                                   const Options& o) {
  std::ostringstream message;
  message << "mrlc_topic: '" << o.topic << "' has readers but no writer yet; waiting for samples\n  readers:";
  for (const EndpointInfo& e : endpoints) message << " " << snapshot.describe(e) << ";";
  message << "\n  participants discovered (" << snapshot.participants.size() << "):";
  for (const auto& [prefix, p] : snapshot.participants) message << " " << (p.name.empty() ? prefix : p.name) << ";";
  std::cerr << message.str() << std::endl;
}

inline std::string type_name_of(const std::vector<EndpointInfo>& endpoints) {
  return endpoints.front().type_name;  // writers first: the type the samples have
}

struct ReaderSetup {
  fdds::DataReaderQos qos;
  std::vector<std::string> partitions;
};

/// The reader QoS that matches every writer discovered so far (unless the user chose otherwise).
inline ReaderSetup reader_setup(const std::vector<EndpointInfo>& endpoints, const ReaderChoice& choice) {
  bool all_reliable = true, all_durable = true, any_writer = false, exclusive = false;
  std::vector<std::string> partitions;
  for (const EndpointInfo& e : endpoints) {
    if (!e.is_writer) continue;
    any_writer = true;
    all_reliable = all_reliable && e.qos.reliable;
    all_durable = all_durable && e.qos.durability >= 1;
    exclusive = exclusive || e.qos.exclusive_ownership;
    for (const std::string& p : e.qos.partitions) {
      if (std::find(partitions.begin(), partitions.end(), p) == partitions.end()) partitions.push_back(p);
    }
  }
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  const bool reliable = choice.reliability == "auto" ? any_writer && all_reliable : choice.reliability == "reliable";
  qos.reliability().kind = reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  const bool durable = choice.durability == "auto" ? any_writer && all_durable : choice.durability == "transient_local";
  qos.durability().kind = durable ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  qos.ownership().kind = exclusive ? fdds::EXCLUSIVE_OWNERSHIP_QOS : fdds::SHARED_OWNERSHIP_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = choice.depth;
  qos.resource_limits().max_samples = choice.depth;
  qos.resource_limits().max_instances = 1;
  qos.resource_limits().max_samples_per_instance = choice.depth;
  qos.resource_limits().allocated_samples = std::min(choice.depth, 64);
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  // Never read a writer's shared-memory pool in place: a slow tool must not hold the writer's samples.
  qos.data_sharing().off();
  return {qos, partitions};
}

}  // namespace mrlc::topic_tool
