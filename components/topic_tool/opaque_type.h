// A TopicDataType that reads any topic without decoding it: it only records the payload size. `hz`
// needs no more, so it works on every type, even one whose TypeObject is incomplete or not announced.
#pragma once

#include <cstdint>
#include <string>

#include <fastdds/dds/topic/TopicDataType.hpp>

namespace mrlc::topic_tool {

struct OpaqueSample {
  std::uint32_t payload_bytes = 0;
};

class OpaqueType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  OpaqueType(const std::string& type_name, bool keyed) {
    setName(type_name.c_str());
    m_typeSize = 1024;  // a first guess for preallocation; larger payloads are reallocated
    m_isGetKeyDefined = keyed;
    // Announce no type of our own, so matching compares the type name only.
    auto_fill_type_object(false);
    auto_fill_type_information(false);
  }

  bool serialize(void*, eprosima::fastrtps::rtps::SerializedPayload_t*) override { return false; }

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    static_cast<OpaqueSample*>(data)->payload_bytes = payload->length;
    return true;
  }

  std::function<std::uint32_t()> getSerializedSizeProvider(void*) override {
    return [] { return std::uint32_t{0}; };
  }

  void* createData() override { return new OpaqueSample(); }
  void deleteData(void* data) override { delete static_cast<OpaqueSample*>(data); }

  // A keyed topic's instances are told apart by the key hash the writer sends; without the type this
  // reader cannot compute one itself.
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

}  // namespace mrlc::topic_tool
