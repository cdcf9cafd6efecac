// mrlc_security_probe: one Fast DDS participant, with DDS Security from the given files or without, that
// writes or reads one MRLC topic for a while: what the keystore test (keystore_test.sh) asks of a keystore.
//
//   mrlc_security_probe --domain D [--identity-ca F --permissions-ca F --governance F --cert F --key F
//                       --permissions F] (--write TOPIC | --read TOPIC) [--type LEAF] [--duration S]
//
// Prints `writer created` / `writer refused` (or reader), `second <s>: <n> samples` each second of reading,
// `received <n>` (reader) or `wrote <n>` (writer) at the end, and what Fast DDS reports of remote
// participants (authenticated, refused). Fast DDS's own log stays on its default consumer (stdout).
// Exit status: 0 done, 2 bad command line, 3 writer or reader refused, 4 participant not created.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <mrlc_idl/mrlc.h>
#include <mrlc_idl/mrlcPubSubTypes.h>

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace msg = mrlc::msg;
using Clock = std::chrono::steady_clock;

constexpr int kExitRefused = 3;
constexpr int kExitNoParticipant = 4;

// A topic's type support and a sample of it, by topic leaf (the IDL's comments, topics.h).
struct TypeEntry {
  std::function<fdds::TopicDataType*()> make_type;
  std::function<std::shared_ptr<void>()> make_sample;
};

template <typename Sample, typename PubSub>
TypeEntry entry() {
  return {[] { return new PubSub(); }, [] { return std::make_shared<Sample>(); }};
}

const std::map<std::string, TypeEntry>& types_by_leaf() {
  static const std::map<std::string, TypeEntry> table = {
      {"joint_state", entry<msg::JointState, msg::JointStatePubSubType>()},
      {"plant_state", entry<msg::PlantState, msg::PlantStatePubSubType>()},
      {"force", entry<msg::ForceMeasurement, msg::ForceMeasurementPubSubType>()},
      {"servo_command", entry<msg::ServoCommand, msg::ServoCommandPubSubType>()},
      {"plant_trace", entry<msg::PlantTrace, msg::PlantTracePubSubType>()},
      {"force_trace", entry<msg::ForceTrace, msg::ForceTracePubSubType>()},
      {"feedforward", entry<msg::FeedforwardProfile, msg::FeedforwardProfilePubSubType>()},
      {"trial_control", entry<msg::TrialControl, msg::TrialControlPubSubType>()},
      {"trial_summary", entry<msg::TrialSummary, msg::TrialSummaryPubSubType>()},
      {"status", entry<msg::ComponentStatus, msg::ComponentStatusPubSubType>()},
  };
  return table;
}

// "mrlc/robot0/status/servo" -> "status", "mrlc/robot0/servo_command" -> "servo_command"; else the name itself.
std::string leaf_of(const std::string& topic) {
  const std::string prefix = "mrlc/robot";
  if (topic.rfind(prefix, 0) != 0) return topic;
  const auto slash = topic.find('/', prefix.size());
  if (slash == std::string::npos) return topic;
  const std::string leaf = topic.substr(slash + 1);
  return leaf.rfind("status/", 0) == 0 ? "status" : leaf;
}

void say(const std::string& line) {
  // Fast DDS logs from its own thread to the same stdout: flushed first, its errors cannot cut into our line
  // (they once did: "2026-12-21 05:55:51.866 writer refused[" and the test's grep for "^writer refused" failed).
  fdds::Log::Flush();
  std::cout << line << std::endl;  // line by line: the test reads it while we run
}

class ParticipantEvents : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    if (info.status == Status::DISCOVERED_PARTICIPANT) say("discovered participant " + guid(info.info.m_guid));
  }
  void onParticipantAuthentication(fdds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHENTICATION_STATUS;
    say(std::string(info.status == Status::AUTHORIZED_PARTICIPANT ? "authenticated participant "
                                                                  : "authentication refused: participant ") +
        guid(info.guid) + (info.status == Status::AUTHORIZED_PARTICIPANT ? "" : " (UNAUTHORIZED_PARTICIPANT)"));
  }
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& status) override {
    say("matched readers: " + std::to_string(status.current_count));
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& status) override {
    say("matched writers: " + std::to_string(status.current_count));
  }
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(sample_.get(), &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      if (info.valid_data) received_.fetch_add(1);
  }

  std::shared_ptr<void> sample_;
  std::atomic<long> received_{0};

 private:
  static std::string guid(const eprosima::fastrtps::rtps::GUID_t& g) {
    std::ostringstream out;
    out << g;
    return out.str();
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mrlc_security_probe: one participant, secured by the given files or not, writes or reads one "
      "MRLC topic for --duration seconds"};
  int domain = 0;
  double duration_s = 5.0;
  std::string identity_ca, permissions_ca, governance, cert, key, permissions, write_topic, read_topic;
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--duration", duration_s, "Seconds to write or read")->check(CLI::Range(0.0, 3600.0));
  app.add_option("--identity-ca", identity_ca, "Identity CA certificate (PEM)")->check(CLI::ExistingFile);
  app.add_option("--permissions-ca", permissions_ca, "Permissions CA certificate (PEM)")->check(CLI::ExistingFile);
  app.add_option("--governance", governance, "Signed governance (S/MIME)")->check(CLI::ExistingFile);
  app.add_option("--cert", cert, "This participant's identity certificate (PEM)")->check(CLI::ExistingFile);
  app.add_option("--key", key, "This participant's private key (PEM)")->check(CLI::ExistingFile);
  app.add_option("--permissions", permissions, "This participant's signed permissions (S/MIME)")
      ->check(CLI::ExistingFile);
  std::string type_leaf;
  app.add_option("--type", type_leaf, "The topic's type, as the MRLC topic leaf that has it (default: from TOPIC)");
  auto* write = app.add_option("--write", write_topic, "Create a writer of TOPIC and write a sample every 50 ms");
  auto* read = app.add_option("--read", read_topic, "Create a reader of TOPIC and count the samples");
  write->excludes(read);
  try {
    app.parse(argc, argv);
    if (write_topic.empty() && read_topic.empty()) throw CLI::ValidationError("--write or --read", "one is required");
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == 0 ? 0 : 2;
  }
  const bool secured = !(identity_ca.empty() && permissions_ca.empty() && governance.empty() && cert.empty() &&
                         key.empty() && permissions.empty());
  if (secured && (identity_ca.empty() || permissions_ca.empty() || governance.empty() || cert.empty() || key.empty() ||
                  permissions.empty())) {
    std::cerr << "mrlc_security_probe: security needs all six files (--identity-ca --permissions-ca --governance "
                 "--cert --key --permissions)\n";
    return 2;
  }
  const std::string topic_name = write_topic.empty() ? read_topic : write_topic;
  const auto type = types_by_leaf().find(type_leaf.empty() ? leaf_of(topic_name) : type_leaf);
  if (type == types_by_leaf().end()) {
    std::cerr << "mrlc_security_probe: no MRLC type for topic '" << topic_name << "' (--type LEAF names one)\n";
    return 2;
  }

  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.name("mrlc_security_probe");
  if (secured) {
    auto uri = [](const std::string& path) { return "file://" + std::filesystem::absolute(path).string(); };
    auto& properties = qos.properties().properties();
    properties.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    properties.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(identity_ca));
    properties.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(cert));
    properties.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(key));
    properties.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    properties.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(permissions_ca));
    properties.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(governance));
    properties.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(permissions));
    properties.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }

  // Warnings too: Fast DDS 2.9.1 gives the reason a remote's handshake fails (its certificate does not verify,
  // ...) as a warning of SECURITY_AUTHENTICATION, on its default consumer (stdout).
  fdds::Log::SetVerbosity(fdds::Log::Warning);
  ParticipantEvents events;
  events.sample_ = type->second.make_sample();
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Not data_on_readers: with it, Fast DDS would hand new samples to the participant's (empty)
  // on_data_on_readers instead of the reader's on_data_available.
  fdds::DomainParticipant* participant =
      factory->create_participant(domain, qos, &events, fdds::StatusMask::all() >> fdds::StatusMask::data_on_readers());
  if (participant == nullptr) {
    fdds::Log::Flush();
    say(std::string("participant refused: create_participant returned null") +
        (secured ? " (Fast DDS 2.9.1 logs why its own certificate fails, above, but gives no reason for "
                   "governance or permissions that fail their signature, validity or subject check)"
                 : ""));
    return kExitNoParticipant;
  }
  say(std::string("participant created") + (secured ? " (secured)" : " (no security)"));

  int status = 0;
  fdds::TypeSupport type_support(type->second.make_type());
  type_support.register_type(participant);
  fdds::Topic* topic = participant->create_topic(topic_name, type_support.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    say("topic refused: create_topic returned null");
    status = kExitRefused;
  } else if (!write_topic.empty()) {
    fdds::Publisher* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::DataWriterQos writer_qos = fdds::DATAWRITER_QOS_DEFAULT;
    writer_qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    fdds::DataWriter* writer =
        publisher != nullptr ? publisher->create_datawriter(topic, writer_qos, &events) : nullptr;
    if (writer == nullptr) {
      say("writer refused");
      status = kExitRefused;
    } else {
      say("writer created");
      const std::shared_ptr<void> sample = type->second.make_sample();
      long wrote = 0;
      const auto end =
          Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(duration_s));
      while (Clock::now() < end) {
        if (writer->write(sample.get())) ++wrote;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      say("wrote " + std::to_string(wrote));
    }
  } else {
    fdds::Subscriber* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos reader_qos = fdds::DATAREADER_QOS_DEFAULT;
    reader_qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    fdds::DataReader* reader =
        subscriber != nullptr ? subscriber->create_datareader(topic, reader_qos, &events) : nullptr;
    if (reader == nullptr) {
      say("reader refused");
      status = kExitRefused;
    } else {
      say("reader created");
      const auto start = Clock::now();
      const auto end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(duration_s));
      long last = 0;
      for (int second = 1; Clock::now() < end; ++second) {
        std::this_thread::sleep_until(std::min<Clock::time_point>(end, start + std::chrono::seconds(second)));
        const long now = events.received_.load();
        say("second " + std::to_string(second) + ": " + std::to_string(now - last) + " samples");
        last = now;
      }
      say("received " + std::to_string(events.received_.load()));
    }
  }
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  fdds::Log::Flush();
  return status;
}
