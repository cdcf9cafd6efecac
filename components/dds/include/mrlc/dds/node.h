// A component's DDS side: its participant, its robot's topics, its heartbeat, and the wait for its peers.
//
// Every component creates one Node, then its writers and readers on the robot's topics (topics.h), then
// calls wait_for_peers(): it returns once every endpoint has matched the peers it needs, or throws naming
// the missing ones after --peer-timeout-s. The heartbeat (ComponentStatus on mrlc/robot<r>/status/<role>)
// says READY from then on (RUNNING once it works on samples); the learner starts trial 0 only when every role
// it needs says READY or RUNNING.
#pragma once

#include <mrlc_idl/mrlcPubSubTypes.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "mrlc/component.h"
#include "mrlc/config.h"
#include "mrlc/dds/participant.h"
#include "mrlc/dds/peers.h"
#include "mrlc/dds/roles.h"
#include "mrlc/dds/topics.h"

namespace mrlc::dds {

/// Realtime mode: the servo command is due once a period, so its writer offers and the plant's reader
/// requests a DDS deadline, and Fast DDS reports missed commands as well (readers without a deadline,
/// e.g. the logger's, still match). The deadline is 1.5 periods: commands arrive one period apart give or
/// take jitter, so a deadline of exactly one period is missed about every step (measured: 717 of 720 at
/// 200 Hz with no command late), while a skipped command leaves a gap of two. In whole milliseconds, plus
/// half of one: after its first miss (there is one between any two trials) Fast DDS 2.9 re-arms a reader's
/// deadline timer with the time left truncated to whole milliseconds (DataReaderImpl::
/// deadline_timer_reschedule), which made 1.5 ms at 1 kHz a 1 ms deadline, missed 25-70 times a trial with
/// no command late. Offered 1.5 periods rounded up to whole ms, plus 0.5 ms, it re-arms at the whole ms
/// (2 ms at 1 kHz: 2 periods; 31 ms at 48.8 Hz). The period comes from the configuration, which is why it is
/// set here and not in the XML profile. Lockstep: no deadline.
template <class Qos>
std::function<void(Qos&)> command_deadline(const TimingConfig& timing) {
  if (timing.mode != TimingConfig::Mode::kRealtime) return {};
  constexpr double kPeriods = 1.5;
  const auto deadline =
      std::chrono::ceil<std::chrono::milliseconds>(std::chrono::duration<double>(kPeriods / timing.realtime_rate_Hz)) +
      std::chrono::microseconds(500);
  return [deadline](Qos& qos) { qos.deadline().period = detail::to_duration(deadline); };
}

/// How long a sample took from its writer's write() to this reader's callback (its source timestamp
/// against this host's clock: meaningful when both ends share a clock, i.e. on one host) [us].
inline double delivery_delay_us(const fdds::SampleInfo& info) {
  const auto sent =
      std::chrono::seconds(info.source_timestamp.seconds()) + std::chrono::nanoseconds(info.source_timestamp.nanosec());
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  return std::chrono::duration<double, std::micro>(now - sent).count();
}

/// Realtime mode: counts the samples that took more than half a period from their writer's write() to this
/// reader's callback and logs them (component::worth_logging). The servo watches the joint states and the
/// plant the commands: together they say which hop a late command lost its time on. Lockstep: nothing.
class SlowDeliveries {
 public:
  /// what: the sample's name in the log, e.g. "joint state".
  SlowDeliveries(const TimingConfig& timing, const char* what)
      : threshold_us_(timing.mode == TimingConfig::Mode::kRealtime ? 0.5e6 / timing.realtime_rate_Hz : 0.0),
        what_(what) {}

  template <class Sample>
  void note(const Sample& sample, const fdds::SampleInfo& info) {
    if (threshold_us_ <= 0) return;
    const double delay_us = delivery_delay_us(info);
    if (delay_us <= threshold_us_) return;
    const std::uint64_t n = ++count_;
    if (component::worth_logging(n))
      spdlog::warn("trial {} step {}: {} delivered {:.0f} us after it was written ({} so far)", sample.trial(),
                   sample.step(), what_, delay_us, n);
  }
  std::uint64_t count() const { return count_; }

 private:
  const double threshold_us_;  // half a period; 0: not watched
  const char* const what_;
  std::atomic<std::uint64_t> count_{0};
};

/// At a stop, how long a writer of per-step samples or trace chunks waits for its readers to acknowledge what
/// it sent: the logger still receives the chunks of the trials the learner has completed.
inline constexpr std::chrono::milliseconds kStopFlush{500};

/// At a stop: waits until the readers acknowledged what these writers sent, kStopFlush for all of them
/// together. Not each: a reader that stopped first never acknowledges, and in realtime mode (where the
/// plant writes until the end) three writers waiting kStopFlush for it in turn outlasted the launcher's 2 s.
template <class... Writers>
void flush_at_stop(Writers&... writers) {
  using std::chrono::nanoseconds;
  const auto deadline = std::chrono::steady_clock::now() + kStopFlush;
  auto left = [&] { return std::max(nanoseconds(0), nanoseconds(deadline - std::chrono::steady_clock::now())); };
  (writers.wait_for_acknowledgments(left()), ...);
}

/// Thrown by Node::wait_for_peers when, with DDS Security, the matching made no progress for
/// kSecurePairingStall while peers were missing: Fast DDS 2.9.1 sometimes leaves the secure endpoint
/// discovery between two participants that start together unfinished for good (measured: 3 of 15 launches
/// of the five roles, every endpoint of one pair of roles unmatched after 20 s; with UDP only, 2 of 15;
/// starting the roles 0.4 s apart, 1 of 15). A new participant pairs afresh: run_with_pairing_retries.
class PairingStalled : public DdsError {
 public:
  using DdsError::DdsError;
};
inline constexpr std::chrono::seconds kSecurePairingStall{5};
inline constexpr int kPairingAttempts = 4;

/// Counters a component reports in its heartbeat; the per-step path only increments them.
struct Counters {
  std::atomic<std::uint64_t> published{0};
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> rejected{0};
  std::atomic<std::uint32_t> deadline_misses{0};
  std::atomic<std::uint32_t> trial{0};
  std::atomic<std::uint32_t> step{0};
};

class Node {
 public:
  explicit Node(const component::Options& options);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// `tweak` edits the XML profile's QoS for what only the configuration knows (the realtime deadline).
  template <class PubSubT>
  Writer<PubSubT> writer(const TopicSpec& spec, std::function<void(fdds::DataWriterQos&)> tweak = {}) {
    return participant_.create_writer<PubSubT>(topic_name(robot_id_, spec), std::string(spec.writer_profile),
                                               std::move(tweak));
  }
  /// A reader whose callback sees only the samples of the topic's own writer: this run's process of the
  /// role that owns the topic (roles.h, peers.h). Any other writer's samples are rejected and counted.
  template <class PubSubT>
  Reader<PubSubT> reader(const TopicSpec& spec,
                         std::function<void(const typename PubSubT::type&, const fdds::SampleInfo&)> on_sample,
                         std::function<void(fdds::DataReaderQos&)> tweak = {}) {
    return peer_reader<PubSubT>(topic_name(robot_id_, spec), spec.leaf, std::string(spec.reader_profile),
                                std::move(on_sample), std::move(tweak));
  }
  /// The heartbeat reader of `role` (mrlc/robot<R>/status/<role>), with the same check.
  Reader<msg::ComponentStatusPubSubType> status_reader(
      const std::string& role, std::function<void(const msg::ComponentStatus&, const fdds::SampleInfo&)> on_sample) {
    return peer_reader<msg::ComponentStatusPubSubType>(status_topic_name(robot_id_, role), "status/" + role,
                                                       std::string(topics::kStatus.reader_profile),
                                                       std::move(on_sample), {});
  }

  /// Waits until each endpoint has matched the peers the role table gives it (roles.h expected_peers: a
  /// writer, this run's process of every role that reads its topic; a reader, the one that writes it; peers.h:
  /// a stranger does not count); throws DdsError naming the missing ones after the peer timeout, or returns
  /// false if a stop was requested meanwhile. Then reports READY.
  bool wait_for_peers(const std::vector<const Endpoint*>& endpoints);
  /// At the end of a run: waits up to `timeout` for the readers of `writer` to acknowledge what it sent. When
  /// some of its matched readers are not this run's peers (a stranger that read the topic and left without a
  /// goodbye stays matched until its lease ends), they are waited for kStrangerGrace only: a live reader,
  /// ours or a tool's, acknowledges within a heartbeat or two (100 ms each, config/dds_profiles.xml), a dead
  /// one never, and its silence must not hold up the end. Returns whether all acknowledged.
  template <class PubSubT>
  bool flush_to_peers(Writer<PubSubT>& writer, std::chrono::milliseconds timeout) {
    if (writer.wait_for_acknowledgments(std::min(timeout, kStrangerGrace))) return true;
    const int strangers = writer.matched_count() - peers_matched(writer);
    if (strangers > 0) {
      spdlog::info("{}: {} reader(s) not of this run have not acknowledged the last samples; not waited for",
                   writer.topic(), strangers);
      return false;
    }
    return writer.wait_for_acknowledgments(timeout - std::min(timeout, kStrangerGrace));
  }
  static constexpr std::chrono::milliseconds kStrangerGrace{1000};

  /// STARTING, READY, RUNNING, STOPPING; FAILED only through fail(), and never left.
  void set_state(msg::ComponentState state) {
    if (state_ != msg::COMPONENT_FAILED) state_ = state;
  }

  /// Publishes a sample. A write Fast DDS refuses (a reliable reader held the writer for longer than its
  /// max_blocking_time, or the writer is gone) is counted and logged, and false is returned: the caller says
  /// what it means for its loop.
  template <class PubSubT>
  [[nodiscard]] bool publish(Writer<PubSubT>& writer, const typename PubSubT::type& sample) {
    if (writer.write(sample)) return true;
    const std::uint64_t n = ++write_failures_;
    if (component::worth_logging(n)) spdlog::error("write to {} refused by Fast DDS ({} so far)", writer.topic(), n);
    return false;
  }
  /// publish() of a sample the run cannot go on without: a refusal fails the role (fail()).
  template <class PubSubT>
  void publish_required(Writer<PubSubT>& writer, const typename PubSubT::type& sample) {
    if (!publish(writer, sample)) fail("a sample the run needs could not be written to " + writer.topic());
  }
  /// The role failed: the reason logged, FAILED in the heartbeat (sent at once), a stop requested. The
  /// role's exit status is then 1 (run_role).
  void fail(const std::string& reason);
  bool failed() const { return state_ == msg::COMPONENT_FAILED; }
  std::uint64_t write_failures() const { return write_failures_; }
  /// Publishes a heartbeat now instead of at the next period: for progress a peer waits on.
  void beat();
  /// Counts a sample that was not used, and says why (the first ten times of each reason, then every 1000th).
  void reject(const char* why);
  /// Counts it without logging (the caller logs, with more detail, when component::worth_logging says so);
  /// returns how many samples were rejected for that reason so far.
  std::uint64_t count_rejected(const char* why);
  /// How many samples were rejected for that reason so far (the adapters' tests read it).
  std::uint64_t rejected_for(const std::string& why) const;

  Participant& participant() { return participant_; }
  Counters& counters() { return counters_; }
  std::uint32_t robot_id() const { return robot_id_; }
  const component::Options& options() const { return options_; }
  /// Samples rejected because their writer is not the topic's own (peers.h), all topics.
  std::uint64_t intruder_samples() const { return intruder_samples_; }

 private:
  template <class PubSubT>
  Reader<PubSubT> peer_reader(const std::string& topic, std::string_view leaf, const std::string& profile,
                              std::function<void(const typename PubSubT::type&, const fdds::SampleInfo&)> on_sample,
                              std::function<void(fdds::DataReaderQos&)> tweak) {
    const std::string owner(writer_role(leaf).value_or(""));
    // One writer per topic: the GUID last admitted is compared first, so the table is consulted once.
    auto admitted = std::make_shared<eprosima::fastrtps::rtps::GUID_t>();
    return participant_.create_reader<PubSubT>(
        topic, profile,
        [this, topic, owner, admitted, cb = std::move(on_sample)](const typename PubSubT::type& sample,
                                                                  const fdds::SampleInfo& info) {
          const eprosima::fastrtps::rtps::GUID_t writer = info.sample_identity.writer_guid();
          if (writer != *admitted) {
            if (!peers_.is_peer(writer.guidPrefix, owner, kDiscoveryGrace)) return reject_intruder(topic, writer);
            *admitted = writer;
          }
          cb(sample, info);
        },
        std::move(tweak));
  }
  /// Counts and logs a sample whose writer is not the topic's own.
  void reject_intruder(const std::string& topic, const eprosima::fastrtps::rtps::GUID_t& writer);
  /// How many of the endpoint's matched remote endpoints are this run's peers of the right role.
  int peers_matched(const Endpoint& endpoint) const;
  static constexpr std::chrono::milliseconds kDiscoveryGrace{200};

  void heartbeat_loop();
  std::mutex beat_mutex_;
  std::condition_variable beat_cv_;
  bool beat_now_ = false;

  component::Options options_;
  std::uint32_t robot_id_;
  PeerTable peers_;       // before participant_: it is the participant's listener, so it must outlive it
  bool secured_ = false;  // DDS Security on (a keystore)
  Participant participant_;
  Counters counters_;
  std::atomic<msg::ComponentState> state_{msg::COMPONENT_STARTING};
  Writer<msg::ComponentStatusPubSubType> status_writer_;
  std::atomic<bool> stopping_{false};
  std::thread heartbeat_;
  mutable std::mutex reject_mutex_;
  std::map<std::string, std::uint64_t> rejected_by_reason_;  // under reject_mutex_
  std::mutex intruder_mutex_;
  std::vector<eprosima::fastrtps::rtps::GUID_t> intruders_;  // writers already logged
  std::atomic<std::uint64_t> intruder_samples_{0};
  std::atomic<std::uint64_t> write_failures_{0};
};

/// Runs body(node) on a new Node for `options` and returns its result; when the pairing stalled
/// (PairingStalled, DDS Security only), again on a new Node, kPairingAttempts times in all. body builds the
/// role on the node, waits for its peers and runs it: it must not have done anything else before its wait.
template <class Body>
int run_with_pairing_retries(const component::Options& options, Body&& body) {
  for (int attempt = 1;; ++attempt) {
    try {
      Node node(options);
      return body(node);
    } catch (const PairingStalled& e) {
      if (attempt >= kPairingAttempts) throw;
      spdlog::warn("{}; again with a new participant (attempt {} of {})", e.what(), attempt + 1, kPairingAttempts);
    }
  }
}

/// The lifecycle every role shares, after its command line and configuration (component.h): a Node for
/// `options` (a new one when the secure pairing stalled), body(node), which creates the role's endpoints,
/// waits for its peers, runs and flushes, and one exit status: body's, 1 if the role failed (Node::fail), or
/// 1 after an exception, which is logged and sent as FAILED in the heartbeat before the node goes.
template <class Body>
int run_role(const component::Options& options, Body&& body) {
  try {
    return run_with_pairing_retries(options, [&](Node& node) {
      int status = 0;
      try {
        status = body(node);
      } catch (const PairingStalled&) {
        throw;
      } catch (const std::exception& e) {
        node.fail(e.what());
        return 1;
      }
      return node.failed() ? 1 : status;
    });
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

}  // namespace mrlc::dds
