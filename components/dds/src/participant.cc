// participant.cc -- see mrlc/dds/participant.h.
#include "mrlc/dds/participant.h"
#include "mrlc/data_files.h"
#include "mrlc/environment.h"

#include <cstdlib>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/types/TypeObjectFactory.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#ifndef MRLC_DDS_PROFILES_DEFAULT
#define MRLC_DDS_PROFILES_DEFAULT ""
#endif

namespace mrlc::dds {

using eprosima::fastrtps::types::ReturnCode_t;

std::string to_string(const ReturnCode_t& rc) {
  switch (rc()) {
    case ReturnCode_t::RETCODE_OK:
      return "OK";
    case ReturnCode_t::RETCODE_ERROR:
      return "ERROR";
    case ReturnCode_t::RETCODE_UNSUPPORTED:
      return "UNSUPPORTED";
    case ReturnCode_t::RETCODE_BAD_PARAMETER:
      return "BAD_PARAMETER";
    case ReturnCode_t::RETCODE_PRECONDITION_NOT_MET:
      return "PRECONDITION_NOT_MET";
    case ReturnCode_t::RETCODE_OUT_OF_RESOURCES:
      return "OUT_OF_RESOURCES";
    case ReturnCode_t::RETCODE_NOT_ENABLED:
      return "NOT_ENABLED";
    case ReturnCode_t::RETCODE_IMMUTABLE_POLICY:
      return "IMMUTABLE_POLICY";
    case ReturnCode_t::RETCODE_INCONSISTENT_POLICY:
      return "INCONSISTENT_POLICY";
    case ReturnCode_t::RETCODE_ALREADY_DELETED:
      return "ALREADY_DELETED";
    case ReturnCode_t::RETCODE_TIMEOUT:
      return "TIMEOUT";
    case ReturnCode_t::RETCODE_NO_DATA:
      return "NO_DATA";
    case ReturnCode_t::RETCODE_ILLEGAL_OPERATION:
      return "ILLEGAL_OPERATION";
    case ReturnCode_t::RETCODE_NOT_ALLOWED_BY_SECURITY:
      return "NOT_ALLOWED_BY_SECURITY";
    default:
      return "RETCODE_" + std::to_string(rc());
  }
}

std::string default_profiles_file() {
  if (const char* env = environment::value(environment::kProfiles)) {
    return env;
  }
  // An installed program reads the installed profiles (<bin>/../share/mrlc/config/), never the source tree
  // it was built from; the build tree has no share/mrlc, so its programs keep the compiled-in path.
  if (const auto installed = installed_data_file("config/dds_profiles.xml"); !installed.empty()) {
    return installed.string();
  }
  return MRLC_DDS_PROFILES_DEFAULT;
}

namespace detail {

/// Owns the DomainParticipant and everything created from it.
struct Core {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  std::uint32_t domain_id = 0;

  mutable std::mutex mutex;                    // guards the maps below
  std::map<std::string, fdds::Topic*> topics;  // topic name -> topic
  std::set<std::string> registered_types;

  Core() = default;
  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;

  ~Core() {
    if (participant == nullptr) {
      return;
    }
    // Deletes publisher, subscriber, all endpoints and topics.
    ReturnCode_t rc = participant->delete_contained_entities();
    if (rc != ReturnCode_t::RETCODE_OK) {
      std::cerr << "mrlc::dds: delete_contained_entities failed: " << to_string(rc) << '\n';
    }
    rc = fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
    if (rc != ReturnCode_t::RETCODE_OK) {
      std::cerr << "mrlc::dds: delete_participant failed: " << to_string(rc) << '\n';
    }
  }

  /// Topic `name` of type `type_name`, created on first use.
  fdds::Topic* topic(const std::string& name, const std::string& type_name) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = topics.find(name);
    if (it != topics.end()) {
      if (it->second->get_type_name() != type_name) {
        throw DdsError("topic '" + name + "' already exists with type '" + it->second->get_type_name() +
                       "', requested '" + type_name + "'");
      }
      return it->second;
    }
    fdds::Topic* t = participant->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) {
      throw DdsError("create_topic('" + name + "', '" + type_name + "') failed");
    }
    topics.emplace(name, t);
    return t;
  }
};

fdds::DataWriter* create_datawriter(Core& core, const std::string& topic, const std::string& type_name,
                                    const std::string& profile, fdds::DataWriterListener* listener,
                                    const std::function<void(fdds::DataWriterQos&)>& tweak) {
  fdds::Topic* t = core.topic(topic, type_name);
  const fdds::StatusMask mask = fdds::StatusMask::publication_matched();
  fdds::DataWriter* w = nullptr;
  if (tweak) {
    fdds::DataWriterQos qos;
    const ReturnCode_t rc = core.publisher->get_datawriter_qos_from_profile(profile, qos);
    if (rc != ReturnCode_t::RETCODE_OK) {
      throw DdsError("get_datawriter_qos_from_profile('" + profile + "') failed: " + to_string(rc) +
                     " (profile not in the loaded XML?)");
    }
    tweak(qos);
    w = core.publisher->create_datawriter(t, qos, listener, mask);
  } else {
    w = core.publisher->create_datawriter_with_profile(t, profile, listener, mask);
  }
  if (w == nullptr) {
    throw DdsError("create_datawriter_with_profile(topic '" + topic + "', profile '" + profile +
                   "') failed (unknown profile, inconsistent QoS, or not allowed by the permissions of "
                   "this participant's identity; see Fast DDS log)");
  }
  return w;
}

fdds::DataReader* create_datareader(Core& core, const std::string& topic, const std::string& type_name,
                                    const std::string& profile, fdds::DataReaderListener* listener, bool data_available,
                                    const std::function<void(fdds::DataReaderQos&)>& tweak) {
  fdds::Topic* t = core.topic(topic, type_name);
  // The listener keeps the matched writers, and takes the samples when there is a callback; other
  // statuses stay pollable.
  fdds::StatusMask mask = fdds::StatusMask::subscription_matched();
  if (data_available) {
    mask << fdds::StatusMask::data_available();
  }
  fdds::DataReader* r = nullptr;
  if (tweak) {
    fdds::DataReaderQos qos;
    const ReturnCode_t rc = core.subscriber->get_datareader_qos_from_profile(profile, qos);
    if (rc != ReturnCode_t::RETCODE_OK) {
      throw DdsError("get_datareader_qos_from_profile('" + profile + "') failed: " + to_string(rc) +
                     " (profile not in the loaded XML?)");
    }
    tweak(qos);
    r = core.subscriber->create_datareader(t, qos, listener, mask);
  } else {
    r = core.subscriber->create_datareader_with_profile(t, profile, listener, mask);
  }
  if (r == nullptr) {
    throw DdsError("create_datareader_with_profile(topic '" + topic + "', profile '" + profile +
                   "') failed (unknown profile, inconsistent QoS, or not allowed by the permissions of "
                   "this participant's identity; see Fast DDS log)");
  }
  return r;
}

void delete_datawriter(Core& core, fdds::DataWriter* writer) noexcept {
  const ReturnCode_t rc = core.publisher->delete_datawriter(writer);
  if (rc != ReturnCode_t::RETCODE_OK) {
    std::cerr << "mrlc::dds: delete_datawriter failed: " << to_string(rc) << '\n';
  }
}

void delete_datareader(Core& core, fdds::DataReader* reader) noexcept {
  const ReturnCode_t rc = core.subscriber->delete_datareader(reader);
  if (rc != ReturnCode_t::RETCODE_OK) {
    std::cerr << "mrlc::dds: delete_datareader failed: " << to_string(rc) << '\n';
  }
}

bool is_type_registered(const Core& core, const std::string& type_name) {
  std::lock_guard<std::mutex> lock(core.mutex);
  return core.registered_types.count(type_name) != 0;
}

}  // namespace detail

// ---------------------------------------------------------------------------

namespace {

/// Runs each TypeObject registrar once per process, and only before the first participant exists: a
/// registrar run after that would race with that participant's discovery thread.
void register_type_objects_once(const std::vector<void (*)()>& registrars) {
  static std::mutex registrars_mutex;
  static std::set<void (*)()> registrars_done;
  static bool participant_created = false;
  std::lock_guard<std::mutex> lock(registrars_mutex);
  for (void (*registrar)() : registrars) {
    if (registrar == nullptr || registrars_done.count(registrar) != 0) {
      continue;
    }
    if (participant_created) {
      throw DdsError(
          "a new type_object_registrar after the first participant of the "
          "process was created: pass all of them to the first participant");
    }
    registrar();
    registrars_done.insert(registrar);
  }
  participant_created = true;
}

/// Loads the XML profiles file, if one is named (loading the same file again in one process is accepted
/// by Fast DDS).
void load_profiles(fdds::DomainParticipantFactory& factory, const std::string& profiles_file) {
  if (profiles_file.empty()) {
    return;
  }
  const ReturnCode_t rc = factory.load_XML_profiles_file(profiles_file);
  if (rc != ReturnCode_t::RETCODE_OK) {
    throw DdsError("load_XML_profiles_file('" + profiles_file + "') failed: " + to_string(rc) +
                   " (missing file or invalid XML; see Fast DDS log)");
  }
}

/// The participant profile's QoS, with the options' name and lease duration.
fdds::DomainParticipantQos profile_qos(fdds::DomainParticipantFactory& factory, const ParticipantOptions& options) {
  fdds::DomainParticipantQos qos;
  const ReturnCode_t rc = factory.get_participant_qos_from_profile(options.participant_profile, qos);
  if (rc != ReturnCode_t::RETCODE_OK) {
    throw DdsError("get_participant_qos_from_profile('" + options.participant_profile + "') failed: " + to_string(rc));
  }
  if (!options.name.empty()) {
    qos.name(options.name);
  }
  if (options.lease_duration_s > 0) {
    // Remote participants drop this one after the lease without an announcement: announce at least
    // three times a lease (the profile's period if shorter), so that a lost announcement costs nothing.
    auto& discovery = qos.wire_protocol().builtin.discovery_config;
    discovery.leaseDuration = eprosima::fastrtps::Duration_t(options.lease_duration_s);
    const double period =
        std::min(discovery.leaseDuration_announcementperiod.to_ns() * 1e-9, options.lease_duration_s / 3);
    discovery.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(period);
  }
  return qos;
}

// The environment variables below are set by mrlc_launch from the deployment (components/launcher/plan.h).

/// MRLC_DDS_TRANSPORT=udp: UDPv4 only (shared memory does not cross hosts or network namespaces); builtin
/// or unset: the profile's. It changes only a participant whose transport comes from the profile.
Transport transport_from_environment(Transport transport) {
  if (const char* env = environment::value(environment::kTransport);
      transport == Transport::Profile && env != nullptr) {
    const std::string value = env;
    if (value == "udp") {
      transport = Transport::UdpOnly;
    } else if (value != "builtin") {
      throw DdsError(std::string(environment::kTransport) + "='" + value + "': expected udp or builtin");
    }
  }
  return transport;
}

/// MRLC_DDS_DISCOVERY_SERVER=IPv4:port: discovery as a client of that Fast DDS Discovery Server (started
/// as fast-discovery-server -i 0), not multicast.
void use_discovery_server_from_environment(fdds::DomainParticipantQos& qos) {
  if (const char* env = environment::value(environment::kDiscoveryServer)) {
    eprosima::fastdds::rtps::RemoteServerList_t servers;
    if (!eprosima::fastdds::rtps::load_environment_server_info(env, servers) || servers.empty()) {
      throw DdsError(std::string(environment::kDiscoveryServer) + "='" + std::string(env) +
                     "': expected the IPv4:port of a Fast DDS Discovery Server");
    }
    auto& discovery = qos.wire_protocol().builtin.discovery_config;
    discovery.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
    discovery.m_DiscoveryServers = servers;
  }
}

/// MRLC_DDS_NETWORK=host: loopback and shared memory only; any or unset: the options'.
Network network_from_environment(Network network) {
  if (const char* env = environment::value(environment::kNetwork)) {
    const std::string value = env;
    if (value == "host") {
      network = Network::Host;
    } else if (value != "any") {
      throw DdsError(std::string(environment::kNetwork) + "='" + value + "': expected host or any");
    }
  }
  return network;
}

/// Sets the transports of the QoS. Host: the UDP transport only on the loopback interface (its unicast
/// sockets bind 127.0.0.1, and it announces no other address), so nothing outside this host can reach the
/// participant. Network applies only to transports set in code: under Host, a profile's transport is replaced
/// by the builtin pair set here.
void use_transports(fdds::DomainParticipantQos& qos, Transport transport, Network network) {
  auto udp = [network] {
    auto descriptor = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    if (network == Network::Host) {
      descriptor->interfaceWhiteList.emplace_back("127.0.0.1");
    }
    return descriptor;
  };
  auto shm = [] { return std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(); };
  if (transport == Transport::Profile && network == Network::Host) {
    transport = Transport::Builtin;
  }
  switch (transport) {
    case Transport::Profile:
      break;
    case Transport::Builtin:
      qos.transport().use_builtin_transports = false;
      qos.transport().user_transports = {shm(), udp()};
      break;
    case Transport::UdpOnly:
      qos.transport().use_builtin_transports = false;
      qos.transport().user_transports = {udp()};
      break;
    case Transport::ShmOnly:
      qos.transport().use_builtin_transports = false;
      qos.transport().user_transports = {shm()};
      break;
  }
}

/// The participant's whole QoS: the profile's, then the environment's transport, discovery and network, then
/// security and user data.
fdds::DomainParticipantQos participant_qos(fdds::DomainParticipantFactory& factory, const ParticipantOptions& options) {
  fdds::DomainParticipantQos qos = profile_qos(factory, options);
  const Transport transport = transport_from_environment(options.transport);
  use_discovery_server_from_environment(qos);
  const Network network = network_from_environment(options.network);
  use_transports(qos, transport, network);
  if (options.security) {
    apply_security(*options.security, qos);
  }
  if (!options.user_data.empty()) {
    qos.user_data().setValue(
        std::vector<eprosima::fastrtps::rtps::octet>(options.user_data.begin(), options.user_data.end()));
  }
  return qos;
}

/// Creates the participant with its one publisher and one subscriber into `core`.
void create_entities(detail::Core& core, fdds::DomainParticipantFactory& factory, const ParticipantOptions& options,
                     const fdds::DomainParticipantQos& qos) {
  core.domain_id = options.domain_id;
  core.participant =
      factory.create_participant(static_cast<fdds::DomainId_t>(options.domain_id), qos, options.listener,
                                 options.listener != nullptr ? options.listener_mask : fdds::StatusMask::none());
  if (core.participant == nullptr) {
    throw DdsError("create_participant(domain " + std::to_string(options.domain_id) + ", profile '" +
                   options.participant_profile + "') failed" +
                   (options.security ? std::string(" (DDS Security: the reason is in the Fast DDS log above: an "
                                                   "identity, permissions or governance file refused, e.g. "
                                                   "expired or not signed by the keystore's CA)")
                                     : std::string()));
  }
  core.publisher = core.participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  if (core.publisher == nullptr) {
    throw DdsError("create_publisher failed");
  }
  core.subscriber = core.participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (core.subscriber == nullptr) {
    throw DdsError("create_subscriber failed");
  }
}

}  // namespace

Participant::Participant(const ParticipantOptions& options) : core_(std::make_shared<detail::Core>()) {
  // If anything below throws, core_ is destroyed with the partially built
  // state and ~Core() deletes whatever was created.
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  if (factory == nullptr) {
    throw DdsError("DomainParticipantFactory::get_instance() returned null");
  }
  // TypeObjects first, while no discovery thread runs in this process.
  register_type_objects_once(options.type_object_registrars);
  load_profiles(*factory, options.profiles_file);
  create_entities(*core_, *factory, options, participant_qos(*factory, options));
}

Participant::~Participant() = default;

fdds::DomainParticipant* Participant::native() const { return core_->participant; }

fdds::Publisher* Participant::publisher() const { return core_->publisher; }

fdds::Subscriber* Participant::subscriber() const { return core_->subscriber; }

std::uint32_t Participant::domain_id() const { return core_->domain_id; }

void Participant::register_type_support(fdds::TypeSupport type) {
  const std::string name = type.get_type_name();

  // Cyclone DDS 0.10 drops samples from writers announcing TypeInformation,
  // so it is not sent. The TypeObject is still announced so that
  // DynamicTypes-based tools can discover the type.
  type->auto_fill_type_information(false);
  type->auto_fill_type_object(true);

  if (eprosima::fastrtps::types::TypeObjectFactory::get_instance()->get_type_object(name, true) == nullptr) {
    throw DdsError("no complete TypeObject registered for '" + name +
                   "': add its register<idl>Types() (generated by 'fastddsgen -typeobject') to "
                   "ParticipantOptions::type_object_registrars");
  }

  const ReturnCode_t rc = type.register_type(core_->participant);
  if (rc != ReturnCode_t::RETCODE_OK) {
    throw DdsError("register_type('" + name + "') failed: " + to_string(rc));
  }
  std::lock_guard<std::mutex> lock(core_->mutex);
  core_->registered_types.insert(name);
}

// ---------------------------------------------------------------------------

std::string MatchResult::message() const {
  if (ok) {
    return {};
  }
  std::ostringstream os;
  os << "not matched after " << waited.count() << " ms:";
  for (const auto& m : missing) {
    os << ' ' << m << ';';
  }
  return os.str();
}

MatchResult wait_for_matched(const std::vector<const Endpoint*>& endpoints, std::chrono::milliseconds timeout,
                             int min_matches) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  MatchResult result;
  for (;;) {
    result.missing.clear();
    for (const Endpoint* e : endpoints) {
      if (e->matched_count() < min_matches) {
        result.missing.push_back(e->description());
      }
    }
    result.waited = std::chrono::duration_cast<std::chrono::milliseconds>(clock::now() - start);
    if (result.missing.empty()) {
      result.ok = true;
      return result;
    }
    if (result.waited >= timeout) {
      return result;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void require_matched(const std::vector<const Endpoint*>& endpoints, std::chrono::milliseconds timeout,
                     int min_matches) {
  const MatchResult r = wait_for_matched(endpoints, timeout, min_matches);
  if (!r.ok) {
    throw DdsError(r.message());
  }
}

}  // namespace mrlc::dds
