#include "mrlc/dds/node.h"

#include <mrlc_idl/mrlcTypeObject.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "mrlc/dds/security.h"

namespace mrlc::dds {

namespace {

ParticipantOptions participant_options(const component::Options& options, PeerTable& peers) {
  ParticipantOptions p;
  p.domain_id = static_cast<std::uint32_t>(options.domain);
  p.profiles_file = default_profiles_file();
  p.name = "mrlc_" + options.role;
  p.type_object_registrars = {&registermrlcTypes};
  p.lease_duration_s = options.pause_tolerance_s;  // a peer paused for less is kept (component.h)
  p.user_data = peer_user_data({run_token_from_environment(), options.role, options.robot_id});
  p.listener = &peers;  // discovery callbacks always reach it; no status callbacks
  if (const std::string keystore = keystore_from_environment(); !keystore.empty()) {
    if (find_role(options.role) == nullptr)
      throw DdsError("DDS Security: role '" + options.role +
                     "' has no permissions in the keystore (roles: plant, "
                     "servo, force_sensor, learner, logger)");
    p.security = keystore_files(keystore, enclave_name(options.robot_id, options.role));
    spdlog::info("DDS Security on: identity and permissions of enclave {} from keystore {}",
                 enclave_name(options.robot_id, options.role), keystore);
  }
  return p;
}

PeerAnnouncement self_announcement(const component::Options& options) {
  const std::string token = run_token_from_environment();
  if (token.empty())
    spdlog::warn(
        "no run token ($MRLC_RUN_TOKEN, set by mrlc_launch): samples are taken from any participant "
        "that announces the right role");
  return {token, options.role, options.robot_id};
}

}  // namespace

Node::Node(const component::Options& options)
    : options_(options),
      robot_id_(options.robot_id),
      peers_(self_announcement(options)),
      secured_(!keystore_from_environment().empty()),
      participant_(participant_options(options, peers_)),
      status_writer_(participant_.create_writer<msg::ComponentStatusPubSubType>(
          status_topic_name(robot_id_, options.role), std::string(topics::kStatus.writer_profile))) {
  heartbeat_ = std::thread([this] { heartbeat_loop(); });
}

Node::~Node() {
  set_state(msg::COMPONENT_STOPPING);  // a FAILED role says so in its last beat
  {
    std::lock_guard<std::mutex> lock(beat_mutex_);
    stopping_ = true;
  }
  beat_cv_.notify_all();
  if (heartbeat_.joinable()) heartbeat_.join();
}

void Node::fail(const std::string& reason) {
  const bool first = !failed();
  state_ = msg::COMPONENT_FAILED;
  if (first) spdlog::error("failed: {}", reason);
  beat();
  component::request_stop();
}

void Node::beat() {
  {
    std::lock_guard<std::mutex> lock(beat_mutex_);
    beat_now_ = true;
  }
  beat_cv_.notify_all();
}

int Node::peers_matched(const Endpoint& endpoint) const {
  const std::string_view leaf = topic_leaf(endpoint.topic());
  int count = 0;
  for (const auto& guid : endpoint.matched_peers()) {
    if (!endpoint.is_writer()) {
      if (peers_.is_peer(guid.guidPrefix, writer_role(leaf).value_or(""))) ++count;
      continue;
    }
    for (const RoleGrants& grants : role_grants()) {
      const bool reads = std::find(grants.subscribe.begin(), grants.subscribe.end(), leaf) != grants.subscribe.end();
      if (reads && peers_.is_peer(guid.guidPrefix, grants.role)) {
        ++count;
        break;
      }
    }
  }
  return count;
}

void Node::reject_intruder(const std::string& topic, const eprosima::fastrtps::rtps::GUID_t& writer) {
  const std::uint64_t n = ++intruder_samples_;
  counters_.rejected++;
  bool first = false;
  {
    std::lock_guard<std::mutex> lock(intruder_mutex_);
    if (std::find(intruders_.begin(), intruders_.end(), writer) == intruders_.end()) {
      intruders_.push_back(writer);
      first = true;
    }
  }
  if (first)
    spdlog::error("intrusion: a writer on {} that is not this run's own, {}: its samples are rejected, never used",
                  topic, peers_.describe(writer.guidPrefix));
  else if (component::worth_logging(n))
    spdlog::warn("{} samples of writers that are not this run's own rejected so far", n);
}

bool Node::wait_for_peers(const std::vector<const Endpoint*>& endpoints) {
  std::vector<std::pair<const Endpoint*, int>> needs;
  for (const Endpoint* endpoint : endpoints)
    needs.emplace_back(endpoint, expected_peers(topic_leaf(endpoint->topic()), endpoint->is_writer()));
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<long>(options_.peer_timeout_s * 1000));
  int matched_before = -1;
  auto progress_at = Clock::now();
  while (true) {
    std::vector<std::string> missing;
    int matched_total = 0;
    for (const auto& [endpoint, count] : needs) {
      const int matched = peers_matched(*endpoint);
      matched_total += matched;
      if (matched < count)
        missing.push_back(endpoint->description() + " (" + std::to_string(matched) + " of " + std::to_string(count) +
                          " peers" +
                          (endpoint->matched_count() > matched
                               ? ", " + std::to_string(endpoint->matched_count() - matched) + " other participant(s)"
                               : std::string()) +
                          ")");
    }
    if (missing.empty()) break;
    if (component::stop_requested()) return false;
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    const auto now = Clock::now();
    if (matched_total != matched_before) {
      matched_before = matched_total;
      progress_at = now;
    } else if (secured_ && now - progress_at > kSecurePairingStall) {
      throw PairingStalled("DDS Security: no new peer matched for " + std::to_string(kSecurePairingStall.count()) +
                           " s while some are missing (" + list +
                           "): Fast DDS 2.9.1 left the secure pairing unfinished");
    }
    if (now > deadline)
      throw DdsError("peers missing after " + std::to_string(options_.peer_timeout_s) + " s: " + list);
    component::wait_for_stop(std::chrono::milliseconds(10));
  }
  state_ = msg::COMPONENT_READY;
  spdlog::info("{}: every peer matched; ready", options_.role);
  return true;
}

void Node::reject(const char* why) {
  if (const std::uint64_t n = count_rejected(why); component::worth_logging(n))
    spdlog::warn("sample rejected: {} ({} so far)", why, n);
}

std::uint64_t Node::count_rejected(const char* why) {
  counters_.rejected++;
  std::uint64_t n = 0;
  {
    std::lock_guard<std::mutex> lock(reject_mutex_);
    n = ++rejected_by_reason_[why];
  }
  return n;
}

std::uint64_t Node::rejected_for(const std::string& why) const {
  std::lock_guard<std::mutex> lock(reject_mutex_);
  const auto it = rejected_by_reason_.find(why);
  return it == rejected_by_reason_.end() ? 0 : it->second;
}

void Node::heartbeat_loop() {
  msg::ComponentStatus status;
  status.robot_id(robot_id_);
  status.role(options_.role);
  std::uint64_t sequence = 0;
  for (bool last = false; !last;) {
    last = stopping_;  // one more beat after the stop: a beat() just before it is not lost, and peers see STOPPING
    status.trial(counters_.trial);
    status.step(counters_.step);
    status.state(state_);
    status.heartbeat_seq(sequence++);
    status.samples_published(counters_.published);
    status.samples_received(counters_.received);
    status.samples_rejected(counters_.rejected);
    status.deadline_misses(counters_.deadline_misses);
    (void)status_writer_.write(status);  // best effort: the next beat repeats it
    if (last) break;
    std::unique_lock<std::mutex> lock(beat_mutex_);
    beat_cv_.wait_for(lock, std::chrono::milliseconds(250), [this] { return beat_now_ || stopping_; });
    beat_now_ = false;
  }
}

}  // namespace mrlc::dds
