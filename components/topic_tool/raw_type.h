// A TopicDataType whose samples are the serialized payload as it travels (the 4-byte encapsulation header
// and the CDR bytes): `record` keeps what a writer sent without decoding it, `play` sends it again as it was.
// For play it can announce a TypeObject (recorded from the original writers), so that tools which learn types
// from TypeObjects (mrlc_topic echo) read the played topics as they read the originals.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <fastrtps/types/TypeIdentifier.h>
#include <fastrtps/types/TypeObject.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

namespace mrlc::topic_tool {

struct RawSample {
  std::vector<std::uint8_t> bytes;  ///< encapsulation header first (00 01: CDR little-endian)
};

class RawType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  /// `max_size`: the largest payload expected (a first guess for preallocation; larger ones reallocate).
  RawType(const std::string& type_name, std::uint32_t max_size) {
    setName(type_name.c_str());
    m_typeSize = max_size < 64 ? 64 : max_size;
    m_isGetKeyDefined = false;     // unkeyed topics only (the MRLC ones are)
    auto_fill_type_object(false);  // announce no type unless announce() is called
    auto_fill_type_information(false);
  }

  /// Announce this TypeObject (complete) and identifier with every endpoint of this type.
  void announce(const eprosima::fastrtps::types::TypeIdentifier& id,
                const eprosima::fastrtps::types::TypeObject& object) {
    type_identifier(eprosima::fastdds::dds::TypeIdV1(id));
    type_object(eprosima::fastdds::dds::TypeObjectV1(object));
  }

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto& bytes = static_cast<RawSample*>(data)->bytes;
    if (bytes.size() < 4 || bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<std::uint32_t>(bytes.size());
    payload->encapsulation = bytes[1] == 1 ? CDR_LE : CDR_BE;
    return true;
  }

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    static_cast<RawSample*>(data)->bytes.assign(payload->data, payload->data + payload->length);
    return true;
  }

  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto size = static_cast<std::uint32_t>(static_cast<RawSample*>(data)->bytes.size());
    return [size] { return size; };
  }

  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

}  // namespace mrlc::topic_tool
