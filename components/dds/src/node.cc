#include "mrlc/dds/node.h"

#include <mrlc_idl/mrlcTypeObject.h>
#include <spdlog/spdlog.h>

#include <chrono>

namespace mrlc::dds {

namespace {

ParticipantOptions participant_options(const component::Options& options) {
  ParticipantOptions p;
  p.domain_id = static_cast<std::uint32_t>(options.domain);
  p.profiles_file = default_profiles_file();
  p.name = "mrlc_" + options.role;
  p.type_object_registrars = {&registermrlcTypes};
  return p;
}

}  // namespace

Node::Node(const component::Options& options)
    : options_(options),
      robot_id_(options.robot_id),
      participant_(participant_options(options)),
      status_writer_(participant_.create_writer<msg::ComponentStatusPubSubType>(
          status_topic_name(robot_id_, options.role), std::string(topics::kStatus.writer_profile))) {
  heartbeat_ = std::thread([this] { heartbeat_loop(); });
}

Node::~Node() {
  state_ = msg::COMPONENT_STOPPING;
  {
    std::lock_guard<std::mutex> lock(beat_mutex_);
    stopping_ = true;
  }
  beat_cv_.notify_all();
  if (heartbeat_.joinable()) heartbeat_.join();
}

void Node::beat() {
  {
    std::lock_guard<std::mutex> lock(beat_mutex_);
    beat_now_ = true;
  }
  beat_cv_.notify_all();
}

bool Node::wait_for_peers(const std::vector<std::pair<const Endpoint*, int>>& needs) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(options_.peer_timeout_s * 1000));
  while (true) {
    std::vector<std::string> missing;
    for (const auto& [endpoint, count] : needs)
      if (endpoint->matched_count() < count)
        missing.push_back(endpoint->description() + " (" + std::to_string(endpoint->matched_count()) + " of " +
                          std::to_string(count) + " peers)");
    if (missing.empty()) break;
    if (component::stop_requested()) return false;
    if (std::chrono::steady_clock::now() > deadline) {
      std::string list;
      for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
      throw DdsError("peers missing after " + std::to_string(options_.peer_timeout_s) + " s: " + list);
    }
    component::wait_for_stop(std::chrono::milliseconds(10));
  }
  state_ = msg::COMPONENT_READY;
  spdlog::info("{}: every peer matched; ready", options_.role);
  return true;
}

void Node::reject(const char* why) {
  if (counters_.rejected++ < 10) spdlog::warn("sample rejected: {}", why);
}

void Node::heartbeat_loop() {
  msg::ComponentStatus status;
  status.robot_id(robot_id_);
  status.role(options_.role);
  std::uint64_t sequence = 0;
  while (!stopping_) {
    status.trial(counters_.trial);
    status.step(counters_.step);
    status.state(state_);
    status.heartbeat_seq(sequence++);
    status.samples_published(counters_.published);
    status.samples_received(counters_.received);
    status.samples_rejected(counters_.rejected);
    status.deadline_misses(counters_.deadline_misses);
    status_writer_.write(status);
    std::unique_lock<std::mutex> lock(beat_mutex_);
    beat_cv_.wait_for(lock, std::chrono::milliseconds(250), [this] { return beat_now_ || stopping_; });
    beat_now_ = false;
  }
}

}  // namespace mrlc::dds
