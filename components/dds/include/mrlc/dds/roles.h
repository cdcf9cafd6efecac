// roles.h -- who writes and who reads each MRLC topic: the role table of the README, as data.
//
// One table serves three purposes, so they cannot drift apart:
//   - the DDS Security permissions document of each role (mrlc_keys, deploy/keys): a role may publish
//     exactly its `publish` topics and subscribe to exactly its `subscribe` topics, per robot;
//   - the peer check of an unsecured run (peers.h): a sample is used only when its writer is the
//     deployment's own process of the role that owns the topic;
//   - the README's table.
// Leaves are relative to mrlc/robot<R>/ (topics.h). No Fast DDS here: plain data.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mrlc::dds {

/// The five roles of a deployment, by name: the one spelling of each, for the table below and the code.
namespace roles {
inline constexpr std::string_view kPlant = "plant";
inline constexpr std::string_view kServo = "servo";
inline constexpr std::string_view kForceSensor = "force_sensor";
inline constexpr std::string_view kLearner = "learner";
inline constexpr std::string_view kLogger = "logger";
}  // namespace roles

struct RoleGrants {
  std::string_view role;
  std::vector<std::string_view> publish;    ///< topic leaves this role writes (its status heartbeat included)
  std::vector<std::string_view> subscribe;  ///< topic leaves this role reads
};

/// The five roles of a deployment and the observer identity of tools (mrlc_topic, recorders): the observer
/// reads every topic of every robot and writes none.
inline const std::vector<RoleGrants>& role_grants() {
  static const std::vector<RoleGrants> table = {
      {roles::kPlant,
       {"joint_state", "plant_state", "plant_trace", "status/plant"},
       {"servo_command", "trial_control"}},
      {roles::kServo, {"servo_command", "status/servo"}, {"joint_state", "feedforward"}},
      {roles::kForceSensor, {"force", "force_trace", "status/force_sensor"}, {"plant_trace"}},
      {roles::kLearner,
       {"feedforward", "trial_control", "trial_summary", "status/learner"},
       {"plant_trace", "force_trace", "status/plant", "status/servo", "status/force_sensor", "status/logger"}},
      {roles::kLogger,
       {"status/logger"},
       {"plant_trace", "force_trace", "feedforward", "trial_control", "trial_summary", "status/plant", "status/servo",
        "status/force_sensor", "status/learner"}},
  };
  return table;
}

inline constexpr std::string_view kObserverRole = "observer";

/// The grants of `role`, or nullptr when it is none of the five.
inline const RoleGrants* find_role(std::string_view role) {
  for (const RoleGrants& grants : role_grants())
    if (grants.role == role) return &grants;
  return nullptr;
}

/// The one role that writes the topic leaf, e.g. "servo_command" -> "servo"; nullopt for an unknown leaf.
inline std::optional<std::string_view> writer_role(std::string_view leaf) {
  for (const RoleGrants& grants : role_grants())
    for (std::string_view published : grants.publish)
      if (published == leaf) return grants.role;
  return std::nullopt;
}

/// How many of the deployment's processes a role's endpoint on `leaf` waits for before READY: a writer, every
/// role that reads the leaf; a reader, the one role that writes it (0 for a leaf nobody reads or writes).
inline int expected_peers(std::string_view leaf, bool writer) {
  if (!writer) return writer_role(leaf) ? 1 : 0;
  int readers = 0;
  for (const RoleGrants& grants : role_grants())
    for (std::string_view read : grants.subscribe)
      if (read == leaf) ++readers;
  return readers;
}

/// The roles whose heartbeat (status/<role>) `role` reads, in the table's order; empty for an unknown role.
inline std::vector<std::string_view> status_roles_read_by(std::string_view role) {
  constexpr std::string_view kStatus = "status/";
  std::vector<std::string_view> roles;
  if (const RoleGrants* grants = find_role(role))
    for (std::string_view leaf : grants->subscribe)
      if (leaf.substr(0, kStatus.size()) == kStatus) roles.push_back(leaf.substr(kStatus.size()));
  return roles;
}

/// "mrlc/robot<R>/<leaf>" -> <leaf>; empty when the name is not an MRLC topic.
inline std::string_view topic_leaf(std::string_view topic) {
  constexpr std::string_view kPrefix = "mrlc/robot";
  if (topic.substr(0, kPrefix.size()) != kPrefix) return {};
  const auto slash = topic.find('/', kPrefix.size());
  if (slash == std::string_view::npos || slash == kPrefix.size()) return {};
  for (std::size_t i = kPrefix.size(); i < slash; ++i)
    if (topic[i] < '0' || topic[i] > '9') return {};
  return topic.substr(slash + 1);
}

}  // namespace mrlc::dds
