// topics.cc -- see mrlc/dds/topics.h.
#include "mrlc/dds/topics.h"

namespace mrlc::dds {

std::string topic_name(std::uint32_t robot_id, std::string_view leaf) {
  std::string name = "mrlc/robot" + std::to_string(robot_id) + "/";
  name.append(leaf);
  return name;
}

std::string status_topic_name(std::uint32_t robot_id, std::string_view role) {
  std::string name = topic_name(robot_id, topics::kStatus);
  name += '/';
  name.append(role);
  return name;
}

}  // namespace mrlc::dds
