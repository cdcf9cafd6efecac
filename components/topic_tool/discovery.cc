#include "discovery.h"

#include <algorithm>
#include <limits>
#include <set>
#include <sstream>

#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/builtin/data/ReaderProxyData.h>
#include <fastdds/rtps/builtin/data/WriterProxyData.h>
#include <fastrtps/types/DynamicType.h>
#include <fastrtps/types/TypeObjectFactory.h>
#include <fastrtps/utils/IPLocator.h>

namespace mrlc::topic_tool {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace types = eprosima::fastrtps::types;

namespace {

template <class T>
std::string text_of(const T& value) {
  std::ostringstream os;
  os << value;
  return os.str();
}

double seconds_of(const eprosima::fastrtps::Duration_t& d) {
  if (d == eprosima::fastrtps::c_TimeInfinite) return std::numeric_limits<double>::infinity();
  return static_cast<double>(d.seconds) + static_cast<double>(d.nanosec) * 1e-9;
}

/// The policies writers and readers share.
template <class Qos>
AnnouncedQos common_qos(const Qos& qos) {
  AnnouncedQos out;
  out.reliable = qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS;
  out.durability = static_cast<int>(qos.m_durability.kind);
  out.exclusive_ownership = qos.m_ownership.kind == fdds::EXCLUSIVE_OWNERSHIP_QOS;
  out.liveliness = static_cast<int>(qos.m_liveliness.kind);
  out.liveliness_lease_s = seconds_of(qos.m_liveliness.lease_duration);
  out.deadline_s = seconds_of(qos.m_deadline.period);
  out.partitions = qos.m_partition.names();
  out.disable_positive_acks = qos.m_disablePositiveACKs.enabled;
  return out;
}

/// The host name a participant announces in its properties (Fast DDS fills them: "<hostname>:<id>").
std::string property(const rtps::ParticipantProxyData& data, const std::string& name) {
  for (const auto& p : data.m_properties) {
    if (p.first() == name) return p.second();
  }
  return {};
}

std::string host_of(const rtps::ParticipantProxyData& data) {
  std::string host = property(data, "fastdds.physical_data.host");
  if (const std::size_t colon = host.rfind(':'); colon != std::string::npos && colon > 0) host.resize(colon);
  if (!host.empty()) return host;
  // No physical data (another vendor, or a participant that does not send them): an IPv4 address.
  for (const auto* list : {&data.default_locators.unicast, &data.metatraffic_locators.unicast}) {
    for (const rtps::Locator_t& locator : *list) {
      if (locator.kind == LOCATOR_KIND_UDPv4 || locator.kind == LOCATOR_KIND_TCPv4) {
        return eprosima::fastrtps::rtps::IPLocator::ip_to_string(locator);
      }
    }
  }
  return "?";
}

}  // namespace

void guard_against_unknown_sequence_elements() {
  // A primitive identifier: Fast DDS then files "UNDEF" beside it and skips the member it cannot build.
  // (A placeholder of its own, a hash identifier, still crashed.) wchar, the rarest primitive: a wchar
  // member of a discovered type gets the type name "UNDEF", with the right kind, so it still decodes.
  types::TypeIdentifier placeholder;
  placeholder._d(types::TK_CHAR16);
  types::TypeObjectFactory::get_instance()->add_type_identifier("UNDEF", &placeholder);
}

std::vector<std::string> DiscoverySnapshot::topics() const {
  std::set<std::string> names;
  for (const EndpointInfo& e : endpoints) names.insert(e.topic);
  return {names.begin(), names.end()};
}

std::vector<EndpointInfo> DiscoverySnapshot::endpoints_of(const std::string& topic) const {
  std::vector<EndpointInfo> out;
  for (const EndpointInfo& e : endpoints) {
    if (e.topic == topic) out.push_back(e);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const EndpointInfo& a, const EndpointInfo& b) { return a.is_writer && !b.is_writer; });
  return out;
}

std::string DiscoverySnapshot::describe(const EndpointInfo& endpoint) const {
  const auto it = participants.find(endpoint.participant_prefix);
  if (it == participants.end()) return "participant " + endpoint.participant_prefix + " (not yet discovered)";
  const ParticipantInfo& p = it->second;
  std::string out = p.name.empty() ? "(unnamed participant)" : p.name;
  out += " (";
  if (!p.pid.empty()) out += "pid " + p.pid + " ";
  out += "on " + p.host + ")";
  return out;
}

void DiscoveryListener::set_own_prefix(std::string prefix) {
  std::lock_guard<std::mutex> lock(mutex_);
  own_prefix_ = std::move(prefix);
}

DiscoverySnapshot DiscoveryListener::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  DiscoverySnapshot out;
  out.participants = participants_;
  for (const auto& [guid, endpoint] : endpoints_) out.endpoints.push_back(endpoint);
  return out;
}

std::optional<types::TypeObject> DiscoveryListener::type_object(const std::string& type_name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = type_objects_.find(type_name);
  if (it == type_objects_.end()) return std::nullopt;
  return it->second;
}

std::optional<types::TypeIdentifier> DiscoveryListener::type_identifier(const std::string& type_name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = type_identifiers_.find(type_name);
  if (it == type_identifiers_.end()) return std::nullopt;
  return it->second;
}

types::DynamicType_ptr DiscoveryListener::dynamic_type(const std::string& type_name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = dynamic_types_.find(type_name);
  return it == dynamic_types_.end() ? types::DynamicType_ptr() : it->second;
}

void DiscoveryListener::on_participant_discovery(fdds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) {
  const std::string prefix = text_of(info.info.m_guid.guidPrefix);
  std::lock_guard<std::mutex> lock(mutex_);
  if (prefix == own_prefix_) return;
  if (info.status == rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ||
      info.status == rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT) {
    participants_.erase(prefix);
    for (auto it = endpoints_.begin(); it != endpoints_.end();) {
      it = it->second.participant_prefix == prefix ? endpoints_.erase(it) : std::next(it);
    }
    return;
  }
  ParticipantInfo& p = participants_[prefix];
  p.guid_prefix = prefix;
  p.name = info.info.m_participantName.to_string();
  p.host = host_of(info.info);
  p.pid = property(info.info, "fastdds.physical_data.process");
  p.user = property(info.info, "fastdds.physical_data.user");
}

void DiscoveryListener::remember_type(const std::string& type_name, bool has_type, const types::TypeObject& object) {
  if (has_type && object._d() == types::EK_COMPLETE && type_objects_.count(type_name) == 0) {
    type_objects_.emplace(type_name, object);
  }
}

void DiscoveryListener::on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) {
  const rtps::WriterProxyData& data = info.info;
  const std::string guid = text_of(data.guid());
  std::lock_guard<std::mutex> lock(mutex_);
  if (text_of(data.guid().guidPrefix) == own_prefix_) return;
  if (info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER) {
    endpoints_.erase(guid);
    return;
  }
  EndpointInfo& e = endpoints_[guid];
  e.guid = guid;
  e.participant_prefix = text_of(data.guid().guidPrefix);
  e.is_writer = true;
  e.topic = data.topicName().to_string();
  e.type_name = data.typeName().to_string();
  e.keyed = data.topicKind() == rtps::WITH_KEY;
  e.qos = common_qos(data.m_qos);
  e.qos.max_blocking_time_s = seconds_of(data.m_qos.m_reliability.max_blocking_time);
  e.qos.ownership_strength = static_cast<int>(data.m_qos.m_ownershipStrength.value);
  e.qos.lifespan_s = seconds_of(data.m_qos.m_lifespan.duration);
  e.qos.data_sharing = static_cast<int>(data.m_qos.data_sharing.kind());
  e.qos.asynchronous_publish = data.m_qos.m_publishMode.kind == fdds::ASYNCHRONOUS_PUBLISH_MODE;
  remember_type(e.type_name, data.has_type(), data.has_type() ? data.type().m_type_object : types::TypeObject());
  if (data.has_type_id() && data.type_id().m_type_identifier._d() == types::EK_COMPLETE &&
      type_identifiers_.count(e.type_name) == 0) {
    type_identifiers_.emplace(e.type_name, data.type_id().m_type_identifier);
  }
}

void DiscoveryListener::on_subscriber_discovery(fdds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) {
  const rtps::ReaderProxyData& data = info.info;
  const std::string guid = text_of(data.guid());
  std::lock_guard<std::mutex> lock(mutex_);
  if (text_of(data.guid().guidPrefix) == own_prefix_) return;
  if (info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER) {
    endpoints_.erase(guid);
    return;
  }
  EndpointInfo& e = endpoints_[guid];
  e.guid = guid;
  e.participant_prefix = text_of(data.guid().guidPrefix);
  e.is_writer = false;
  e.topic = data.topicName().to_string();
  e.type_name = data.typeName().to_string();
  e.keyed = data.topicKind() == rtps::WITH_KEY;
  e.qos = common_qos(data.m_qos);
  remember_type(e.type_name, data.has_type(), data.has_type() ? data.type().m_type_object : types::TypeObject());
}

void DiscoveryListener::on_type_discovery(fdds::DomainParticipant*, const rtps::SampleIdentity&,
                                          const eprosima::fastrtps::string_255&, const types::TypeIdentifier*,
                                          const types::TypeObject*, types::DynamicType_ptr dyn_type) {
  if (!dyn_type) return;
  std::lock_guard<std::mutex> lock(mutex_);
  dynamic_types_.emplace(dyn_type->get_name(), dyn_type);
}

}  // namespace mrlc::topic_tool
