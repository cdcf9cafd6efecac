// learner_node.cc -- see learner_node.h.
#include "learner_node.h"

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <type_traits>

#include "mrlc/component.h"
#include "mrlc/dds/convert.h"
#include "mrlc/dds/trace.h"
#include "mrlc/run_files.h"
#include "mrlc/trial_assembly.h"

namespace mrlc {

namespace fs = std::filesystem;

template <class Chunk, class Add>
void LearnerNode::add(const Chunk& chunk, Add&& add_to_assembler) {
  std::lock_guard<std::mutex> lock(mutex_);
  node_.counters().received++;
  const char* why = dds::chunk_error(chunk, node_.robot_id(), kernel_.steps(), checks_);
  if (why == nullptr) {
    const TrialAssembler::Verdict verdict = add_to_assembler();
    if (verdict != TrialAssembler::Verdict::kAccepted) why = describe(verdict);
  }
  if (why != nullptr) {
    if (why == describe(TrialAssembler::Verdict::kConflict) && integrity_error_.empty()) {
      integrity_error_ = std::string(std::is_same_v<Chunk, msg::PlantTrace> ? "plant_trace" : "force_trace") +
                         ": trial " + std::to_string(chunk.trial()) + ", a chunk from step " +
                         std::to_string(chunk.step()) + " differs from the one already received for those steps";
      wake_.notify_all();
    }
    if (const std::uint64_t n = node_.count_rejected(why); component::worth_logging(n))
      spdlog::warn("trace chunk rejected: trial {} step {} (assembling trial {}): {} ({} so far)", chunk.trial(),
                   chunk.step(), kernel_.assembler().trial(), why, n);
    return;
  }
  if (kernel_.assembler().complete()) wake_.notify_all();
}

LearnerNode::LearnerNode(const Config& config, dds::Node& node)
    : control_period_s_(config.task.control_period_s()),
      checks_(config.plant),
      node_(node),
      kernel_(config),
      profile_writer_(node.writer<msg::FeedforwardProfilePubSubType>(dds::topics::kFeedforward)),
      control_writer_(node.writer<msg::TrialControlPubSubType>(dds::topics::kTrialControl)),
      summary_writer_(node.writer<msg::TrialSummaryPubSubType>(dds::topics::kTrialSummary)),
      plant_trace_reader_(node.reader<msg::PlantTracePubSubType>(
          dds::topics::kPlantTrace,
          [this](const msg::PlantTrace& chunk, const auto&) {
            add(chunk, [&] {
              const auto verdict = dds::add_chunk(chunk, kernel_.assembler(), /*with_commands=*/false);
              if (verdict == TrialAssembler::Verdict::kAccepted)
                deadline_misses_ = std::max(deadline_misses_, chunk.deadline_misses());
              return verdict;
            });
          })),
      force_trace_reader_(node.reader<msg::ForceTracePubSubType>(
          dds::topics::kForceTrace, [this](const msg::ForceTrace& chunk, const auto&) {
            add(chunk, [&] { return dds::add_chunk(chunk, kernel_.assembler()); });
          })) {
  for (std::string_view role : status_roles_) {
    status_readers_.push_back(node.status_reader(std::string(role), [this](const msg::ComponentStatus& s, const auto&) {
      std::lock_guard<std::mutex> lock(mutex_);
      peer_state_[s.role().to_string()] = s.state();
      if (s.role().to_string() == dds::roles::kLogger) logger_done_ = static_cast<int>(s.trial());
      wake_.notify_all();
    }));
  }
}

int LearnerNode::run() {
  std::vector<const dds::Endpoint*> endpoints = {&profile_writer_, &control_writer_, &summary_writer_,
                                                 &plant_trace_reader_, &force_trace_reader_};
  for (const auto& reader : status_readers_) endpoints.push_back(&reader);
  if (!node_.wait_for_peers(endpoints)) return 0;
  if (!wait_until_peers_ready()) return component::stop_requested() ? 0 : 1;

  const fs::path run_dir(node_.options().run_dir);
  // The run's files must agree (mrlc_launch --resume makes them): this only checks, and throws if not.
  prepare_resume(run_dir, kernel_.steps(), /*with_steps=*/false, /*repair=*/false);
  LearnerState saved;
  if (saved.load(run_dir)) {
    kernel_.resume(saved.next_trial, saved.feedforward);
    spdlog::info("resuming from {}: trial {} is next", LearnerState::path_in(run_dir).string(), saved.next_trial);
  }
  const int first = kernel_.next_trial();
  node_.set_state(msg::COMPONENT_RUNNING);
  const auto experiment_start = std::chrono::steady_clock::now();
  double logger_wait_s = 0, trials_s = 0;  // where the wall time goes: waiting for the logger, running trials
  while (!kernel_.done()) {
    const int k = kernel_.next_trial();
    const auto waiting = std::chrono::steady_clock::now();
    if (!wait_for_logger(k, run_dir)) return 0;
    const auto started = std::chrono::steady_clock::now();
    logger_wait_s += std::chrono::duration<double>(started - waiting).count();
    start_trial(k);
    if (!wait_for_trial(k)) return component::stop_requested() ? 0 : 1;
    const auto complete = std::chrono::steady_clock::now();
    trials_s += std::chrono::duration<double>(complete - started).count();
    LearnerOutcome outcome;
    {
      std::lock_guard<std::mutex> lock(mutex_);  // late repeats of the trial's chunks still arrive
      outcome = kernel_.finish_trial();
    }
    if (outcome.refused)
      throw std::runtime_error(outcome.refused.message() + ": stopping; neither is published or saved");
    LearnerState{k + 1, *outcome.next}.save_pending(run_dir);  // committed once the logger has recorded trial k
    publish_summary(outcome.summary);
    publish_control(k, msg::TRIAL_END, "");
  }
  if (first < kernel_.trials() && !wait_for_logger(kernel_.trials(), run_dir)) return 0;
  // Every trial recorded and the last state committed: the logger waits for this before it exits.
  node_.counters().trial = static_cast<std::uint32_t>(kernel_.trials());
  node_.set_state(msg::COMPONENT_STOPPING);
  node_.beat();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - experiment_start).count();
  const double simulated_s = (kernel_.trials() - first) * kernel_.steps() * control_period_s_;
  YAML::Emitter timing;
  timing.SetDoublePrecision(6);  // figures of a measurement: six digits, not the double's 17
  timing << YAML::Comment(
                "from START of the first trial to the end of the last, this learner's trials only; of the wall "
                "time:\ntrials_s: START(k) to the trial's last sample; logger_wait_s: waiting for the logger "
                "before START(k)")
         << YAML::BeginMap << YAML::Key << "trials" << YAML::Value << kernel_.trials() - first << YAML::Key
         << "experiment_wall_s" << YAML::Value << wall_s << YAML::Key << "simulated_s" << YAML::Value << simulated_s
         << YAML::Key << "realtime_factor" << YAML::Value << simulated_s / wall_s << YAML::Key << "trials_s"
         << YAML::Value << trials_s << YAML::Key << "logger_wait_s" << YAML::Value << logger_wait_s << YAML::EndMap;
  write_text_file(run_dir / "learner_timing.yaml", std::string(timing.c_str()) + "\n");
  spdlog::info("{:.1f} s simulated in {:.2f} s ({:.0f}x real time)", simulated_s, wall_s, simulated_s / wall_s);
  // Let the logger and the plant acknowledge the last samples before the participant goes away (not a
  // stranger that read them: dds::Node::flush_to_peers).
  node_.flush_to_peers(summary_writer_, std::chrono::seconds(5));
  node_.flush_to_peers(control_writer_, std::chrono::seconds(5));
  spdlog::info("{} trials done; {} samples rejected", kernel_.trials(), node_.counters().rejected.load());
  return 0;
}

bool LearnerNode::wait_until_peers_ready() {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(node_.options().peer_timeout_s * 1000));
  std::unique_lock<std::mutex> lock(mutex_);
  while (!component::stop_requested()) {
    std::string waiting;
    for (std::string_view role : status_roles_) {
      // RUNNING comes only after READY: a role that already works on samples (a forged identity's, before
      // trial 0) has its peers, and what it makes of the samples is its own check's to stop on.
      const auto it = peer_state_.find(std::string(role));
      const bool ready =
          it != peer_state_.end() && (it->second == msg::COMPONENT_READY || it->second == msg::COMPONENT_RUNNING);
      if (!ready) waiting += " " + std::string(role);
    }
    if (waiting.empty()) return true;
    if (std::chrono::steady_clock::now() > deadline) {
      spdlog::error("not ready after {} s:{}", node_.options().peer_timeout_s, waiting);
      return false;
    }
    wake_.wait_for(lock, std::chrono::milliseconds(50));
  }
  return false;
}

bool LearnerNode::wait_for_logger(int k, const fs::path& run_dir) {
  const auto give_up = component::silence_limit(node_.options());
  std::unique_lock<std::mutex> lock(mutex_);
  auto start = std::chrono::steady_clock::now();
  auto last_warning = start;
  component::PauseDetector pause;
  while (logger_done_ < k) {
    if (component::stop_requested()) return false;
    wake_.wait_for(lock, std::chrono::milliseconds(50));
    start += pause.poll();
    const auto now = std::chrono::steady_clock::now();
    if (now - start > give_up) {
      spdlog::error("trial {}: the logger recorded {} trials and made no progress for {:.0f} s; going on", k,
                    logger_done_, std::chrono::duration<double>(give_up).count());
      return true;
    }
    if (now - last_warning > std::chrono::seconds(5)) {
      spdlog::warn("trial {} waits for the logger: {} trials recorded so far", k, logger_done_);
      last_warning = now;
    }
  }
  lock.unlock();
  if (LearnerState::commit_pending(run_dir)) spdlog::debug("state before trial {} committed", k);
  return true;
}

void LearnerNode::start_trial(int k) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    dds::from_profile(kernel_.start_trial(), profile_);
    deadline_misses_ = 0;
  }
  dds::stamp(profile_, node_.robot_id(), static_cast<std::uint32_t>(k), 0);
  node_.publish_required(profile_writer_, profile_);
  publish_control(k, msg::TRIAL_START, "");
  node_.counters().trial = static_cast<std::uint32_t>(k);
}

bool LearnerNode::wait_for_trial(int k) {
  const auto stall = component::silence_limit(node_.options());
  std::unique_lock<std::mutex> lock(mutex_);
  auto last_progress = std::chrono::steady_clock::now();
  component::PauseDetector pause;
  // Progress is what the trial still lacks getting smaller: samples that were rejected are none.
  auto last_missing = kernel_.missing();
  while (!kernel_.assembler().complete()) {
    if (component::stop_requested()) return false;
    if (!integrity_error_.empty())
      throw std::runtime_error("integrity error: " + integrity_error_ +
                               " (two writers of one topic: stopping, nothing of this trial is used)");
    wake_.wait_for(lock, std::chrono::milliseconds(50));
    last_progress += pause.poll();
    if (kernel_.missing() != last_missing) {
      last_missing = kernel_.missing();
      last_progress = std::chrono::steady_clock::now();
    } else if (std::chrono::steady_clock::now() - last_progress > stall) {
      const std::string reason = "no samples for " +
                                 std::to_string(std::chrono::duration_cast<std::chrono::seconds>(stall).count()) +
                                 " s; missing " + kernel_.describe_missing();
      spdlog::error("trial {} aborted: {}", k, reason);
      lock.unlock();
      publish_control(k, msg::TRIAL_ABORT, reason.substr(0, 64));
      return false;
    }
  }
  return true;
}

void LearnerNode::publish_control(int k, msg::TrialCommand command, const std::string& reason) {
  dds::stamp(control_, node_.robot_id(), static_cast<std::uint32_t>(k), 0);
  control_.command(command);
  control_.num_steps(static_cast<std::uint32_t>(kernel_.steps()));
  control_.reason(reason);
  node_.publish_required(control_writer_, control_);
}

void LearnerNode::publish_summary(const TrialSummary& summary) {
  dds::stamp(summary_, node_.robot_id(), static_cast<std::uint32_t>(summary.trial),
             static_cast<std::uint32_t>(kernel_.steps()));
  dds::from_summary(summary, summary_);
  summary_.deadline_misses(deadline_misses_);  // the plant's count (realtime mode), complete with step N
  node_.publish_required(summary_writer_, summary_);
}

}  // namespace mrlc
