// topics.h -- topic names and the QoS profile of every MRLC topic.
//
// One set of topics per robot (see the comment at the top of idl/mrlc.idl for
// why samples are not keyed):
//     mrlc/robot<id>/<leaf>           e.g. mrlc/robot0/joint_state
//     mrlc/robot<id>/status/<role>    one heartbeat topic per component
// Every topic has exactly one writer. The profile names refer to
// config/dds_profiles.xml.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace mrlc::dds {

/// A topic leaf name with the XML profiles its writer and readers use.
struct TopicSpec {
  std::string_view leaf;
  std::string_view writer_profile;
  std::string_view reader_profile;
};

namespace topics {

// Each topic's QoS is its profile's in config/dds_profiles.xml, the one place it is stated.
// Lockstep samples of the closed loop.
inline constexpr TopicSpec kJointState{"joint_state", "lockstep_writer", "lockstep_reader"};
inline constexpr TopicSpec kPlantState{"plant_state", "lockstep_writer", "lockstep_reader"};
inline constexpr TopicSpec kForce{"force", "lockstep_writer", "lockstep_reader"};
inline constexpr TopicSpec kServoCommand{"servo_command", "lockstep_writer", "lockstep_reader"};
// A trial's per-step signals in chunks, for learner and logger.
inline constexpr TopicSpec kPlantTrace{"plant_trace", "trace_writer", "trace_reader"};
inline constexpr TopicSpec kForceTrace{"force_trace", "trace_writer", "trace_reader"};
// Learned feedforward m_k (transient-local: a late joiner gets the current one).
inline constexpr TopicSpec kFeedforward{"feedforward", "feedforward_writer", "feedforward_reader"};
// Trial events.
inline constexpr TopicSpec kTrialControl{"trial_control", "control_writer", "control_reader"};
inline constexpr TopicSpec kTrialSummary{"trial_summary", "control_writer", "control_reader"};
// Heartbeats; leaf is "status/<role>".
inline constexpr TopicSpec kStatus{"status", "status_writer", "status_reader"};

}  // namespace topics

/// "mrlc/robot<robot_id>/<leaf>"
std::string topic_name(std::uint32_t robot_id, std::string_view leaf);

/// "mrlc/robot<robot_id>/<spec.leaf>"
inline std::string topic_name(std::uint32_t robot_id, const TopicSpec& spec) { return topic_name(robot_id, spec.leaf); }

/// "mrlc/robot<robot_id>/status/<role>"
std::string status_topic_name(std::uint32_t robot_id, std::string_view role);

}  // namespace mrlc::dds
