// What mrlc_topic learns of a domain from discovery alone: participants (name, host, pid), every writer
// and reader (topic, type name, QoS as announced) and the types the writers announce.
//
// A DomainParticipantListener: Fast DDS calls it from its discovery threads, the tool reads snapshots
// from the main thread, so every access goes through one mutex.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <fastrtps/types/DynamicTypePtr.h>
#include <fastrtps/types/TypeObject.h>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

namespace mrlc::topic_tool {

/// The QoS an endpoint announces in its discovery data (SEDP). History and resource limits are local
/// settings that discovery does not carry.
struct AnnouncedQos {
  bool reliable = false;
  double max_blocking_time_s = 0.0;  ///< writers only
  int durability = 0;                ///< 0 VOLATILE, 1 TRANSIENT_LOCAL, 2 TRANSIENT, 3 PERSISTENT
  bool exclusive_ownership = false;
  int ownership_strength = 0;       ///< writers only
  int liveliness = 0;               ///< 0 AUTOMATIC, 1 MANUAL_BY_PARTICIPANT, 2 MANUAL_BY_TOPIC
  double liveliness_lease_s = 0.0;  ///< infinite: a huge number
  double deadline_s = 0.0;
  double lifespan_s = 0.0;  ///< writers only
  std::vector<std::string> partitions;
  int data_sharing = 0;  ///< 1 AUTO, 2 ON, 3 OFF
  bool disable_positive_acks = false;
  bool asynchronous_publish = false;  ///< writers only
};

struct EndpointInfo {
  std::string guid;
  std::string participant_prefix;  ///< key of ParticipantInfo
  bool is_writer = false;
  std::string topic;
  std::string type_name;
  bool keyed = false;
  AnnouncedQos qos;
};

struct ParticipantInfo {
  std::string guid_prefix;
  std::string name;
  std::string host;  ///< host name it announces, else an IPv4 address it listens on, else "?"
  std::string pid;   ///< process id it announces, or ""
  std::string user;
};

struct DiscoverySnapshot {
  std::map<std::string, ParticipantInfo> participants;  ///< by GUID prefix
  std::vector<EndpointInfo> endpoints;                  ///< by topic, writers first
  std::vector<std::string> topics() const;              ///< sorted, each once
  std::vector<EndpointInfo> endpoints_of(const std::string& topic) const;
  std::string describe(const EndpointInfo& endpoint) const;  ///< "mrlc_plant (pid 123 on vm)"
};

class DiscoveryListener : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  /// Our own participant, whose endpoints are left out.
  void set_own_prefix(std::string prefix);

  DiscoverySnapshot snapshot() const;
  /// The complete TypeObject a writer (or reader) announced for `type_name`, if any.
  std::optional<eprosima::fastrtps::types::TypeObject> type_object(const std::string& type_name) const;
  /// The identifier (complete hash) a writer announced with that TypeObject, if any.
  std::optional<eprosima::fastrtps::types::TypeIdentifier> type_identifier(const std::string& type_name) const;
  /// The DynamicType Fast DDS built from it (on_type_discovery), if any.
  eprosima::fastrtps::types::DynamicType_ptr dynamic_type(const std::string& type_name) const;

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  void on_type_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                         const eprosima::fastrtps::rtps::SampleIdentity& request_sample_id,
                         const eprosima::fastrtps::string_255& topic,
                         const eprosima::fastrtps::types::TypeIdentifier* identifier,
                         const eprosima::fastrtps::types::TypeObject* object,
                         eprosima::fastrtps::types::DynamicType_ptr dyn_type) override;

 private:
  void remember_type(const std::string& type_name, bool has_type, const eprosima::fastrtps::types::TypeObject& object);

  mutable std::mutex mutex_;
  std::string own_prefix_;
  std::map<std::string, ParticipantInfo> participants_;
  std::map<std::string, EndpointInfo> endpoints_;  ///< by GUID
  std::map<std::string, eprosima::fastrtps::types::TypeObject> type_objects_;
  std::map<std::string, eprosima::fastrtps::types::TypeIdentifier> type_identifiers_;
  std::map<std::string, eprosima::fastrtps::types::DynamicType_ptr> dynamic_types_;
};

/// Fast DDS 2.9 dereferences a null pointer, in its discovery thread, while it builds the DynamicType of a
/// discovered type with a sequence of a type it knows only by hash (a sequence of structs: the MRLC types
/// had one, FeedforwardProfile's sequence<JointVector>, and the tool crashed on discovering it; they have
/// flat sequences now, other projects' types may not).
/// Filing an identifier under the name its lookup falls back to ("UNDEF") turns that into a member left
/// out of the DynamicType, which describe_type() reports as unresolved. Call once, before the first
/// participant exists.
void guard_against_unknown_sequence_elements();

}  // namespace mrlc::topic_tool
