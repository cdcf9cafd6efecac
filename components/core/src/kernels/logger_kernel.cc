#include "mrlc/kernels/logger_kernel.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "mrlc/disturbance.h"
#include "mrlc/learning.h"
#include "mrlc/reference_trajectory.h"

namespace mrlc {

namespace {

using Channel = TrialAssembler::Stream;
constexpr std::array<Channel, 4> kStreams = {Channel::kJointState, Channel::kForce, Channel::kPlantState,
                                             Channel::kCommand};

const char* stream_name(Channel stream) {
  switch (stream) {
    case Channel::kJointState:
      return "joint_state";
    case Channel::kForce:
      return "force";
    case Channel::kPlantState:
      return "plant_state";
    case Channel::kCommand:
      return "servo_command";
  }
  return "?";
}

long whole_seconds(std::chrono::steady_clock::duration d) {
  return static_cast<long>(std::chrono::duration_cast<std::chrono::seconds>(d).count());
}

}  // namespace

const char* topic_name(RecordedTopic topic) {
  switch (topic) {
    case RecordedTopic::kPlantTrace:
      return "plant_trace";
    case RecordedTopic::kForceTrace:
      return "force_trace";
    case RecordedTopic::kFeedforward:
      return "feedforward";
    case RecordedTopic::kSummary:
      return "trial_summary";
    case RecordedTopic::kControl:
      return "trial_control";
  }
  return "?";
}

LoggerKernel::LoggerKernel(const Config& config, int first_trial, Clock::duration silence, Time now)
    : config_(config),
      steps_(config.task.steps),
      trials_(config.experiment.trials),
      checks_(config.plant),
      reference_model_(ReferenceModel::make(config.reference_model, config.task.control_period_s())),
      silence_(silence),
      no_feedforward_(static_cast<std::size_t>(config.task.steps), Vec3::Zero()),
      next_(first_trial),
      last_used_(now) {
  const ReferenceTrajectory trajectory(config.task);
  desired_.reserve(static_cast<std::size_t>(steps_) + 1);
  for (int j = 0; j <= steps_; ++j) desired_.push_back(trajectory.at_step(j).state());
  for (Slot& slot : slots_) {
    slot.profile.resize(static_cast<std::size_t>(steps_));
    slot.held.assign(static_cast<std::size_t>(steps_), 0);
    slot.abort_reason.reserve(80);
  }
}

const char* LoggerKernel::reject(RecordedTopic topic, const char* why) {
  ++report_.counts[static_cast<std::size_t>(topic)].rejected;
  last_refusal_ = why;
  return why;
}

const char* LoggerKernel::refused(RecordedTopic topic, const char* why) {
  count_received(topic);
  return reject(topic, why);
}

LoggerKernel::Slot* LoggerKernel::slot_for(RecordedTopic topic, int k) {
  if (k < next_) {
    reject(topic, "trial already written or given up");
    return nullptr;
  }
  if (k >= trials_) {
    reject(topic, "trial beyond the configured trials");
    return nullptr;
  }
  Slot* free_slot = nullptr;
  for (Slot& slot : slots_) {
    if (slot.trial == k) return &slot;
    if (slot.trial < 0 && !slot.writing && free_slot == nullptr) free_slot = &slot;
  }
  if (free_slot == nullptr) {
    reject(topic, "too many trials in flight");
    return nullptr;
  }
  if (!free_slot->assembler)
    free_slot->assembler =
        std::make_unique<TrialAssembler>(steps_, std::vector<Channel>(kStreams.begin(), kStreams.end()));
  reset(*free_slot, k);
  return free_slot;
}

void LoggerKernel::reset(Slot& slot, int k) {
  slot.trial = k;
  slot.writing = false;
  slot.assembler->begin(k, desired_, no_feedforward_);
  slot.started = slot.has_summary = slot.has_profile = slot.aborted = false;
  std::fill(slot.held.begin(), slot.held.end(), 0);
  slot.abort_reason.clear();
}

const char* LoggerKernel::take_traces(const TrialRecord& r, Time now) {
  const auto k = static_cast<std::uint32_t>(r.trial);
  const auto states = static_cast<std::uint32_t>(r.steps() + 1), commands = static_cast<std::uint32_t>(r.steps());
  if (const char* why = chunk(RecordedTopic::kPlantTrace, r.trial, 0, now, [&](TrialAssembler& a, std::vector<char>&) {
        for (const auto& [stream, n] :
             {std::pair{Channel::kJointState, states}, std::pair{Channel::kPlantState, states},
              std::pair{Channel::kCommand, commands}})
          if (const TrialAssembler::Verdict v = a.check_chunk(stream, k, 0, n); v != TrialAssembler::Verdict::kAccepted)
            return v;
        for (std::uint32_t j = 0; j < states; ++j) {
          a.add_joint_state(k, j, r.measured[j]);
          a.add_plant_state(k, j, r.true_state[j], r.force_true[j]);
          if (j < commands) a.add_command(k, j, r.command[j], r.feedforward[j]);
        }
        return TrialAssembler::Verdict::kAccepted;
      }))
    return why;
  return chunk(RecordedTopic::kForceTrace, r.trial, 0, now, [&](TrialAssembler& a, std::vector<char>&) {
    if (const TrialAssembler::Verdict v = a.check_chunk(Channel::kForce, k, 0, states);
        v != TrialAssembler::Verdict::kAccepted)
      return v;
    for (std::uint32_t j = 0; j < states; ++j) a.add_force(k, j, r.force_measured[j]);
    return TrialAssembler::Verdict::kAccepted;
  });
}

const char* LoggerKernel::profile(int k, const FeedforwardProfile& m, Time now) {
  count_received(RecordedTopic::kFeedforward);
  if (static_cast<int>(m.size()) != steps_) return reject(RecordedTopic::kFeedforward, "profile of the wrong length");
  if (const char* why = checks_.profile(m)) return reject(RecordedTopic::kFeedforward, why);
  Slot* slot = slot_for(RecordedTopic::kFeedforward, k);
  if (slot == nullptr) return last_refusal_;
  if (slot->has_profile) return reject(RecordedTopic::kFeedforward, "second profile for the trial");
  std::copy(m.begin(), m.end(), slot->profile.begin());
  slot->has_profile = true;
  last_used_ = now;
  return nullptr;
}

const char* LoggerKernel::summary(const TrialSummary& s, std::uint32_t deadline_misses, Time now) {
  count_received(RecordedTopic::kSummary);
  if (const char* why = checks_.summary(s)) return reject(RecordedTopic::kSummary, why);
  // Noted even when the summary finds no slot (too many trials in flight): the trials before it must still
  // be given up in time, or the logger would wait for them forever.
  const int k = s.trial;
  if (k > latest_summary_ && k < trials_) {
    latest_summary_ = k;
    latest_summary_at_ = now;
  }
  Slot* slot = slot_for(RecordedTopic::kSummary, k);
  if (slot == nullptr) return last_refusal_;
  if (slot->has_summary) {
    const bool same = slot->summary == s && slot->deadline_misses == deadline_misses;
    if (!same) note_conflict(RecordedTopic::kSummary, k, static_cast<std::uint32_t>(steps_));
    return reject(RecordedTopic::kSummary, same ? "duplicate summary" : "conflicting summary");
  }
  slot->summary = s;
  slot->deadline_misses = deadline_misses;
  slot->has_summary = true;
  last_used_ = now;
  if (!slot->aborted) slot->closing_since = now;
  return nullptr;
}

const char* LoggerKernel::start(int k, int steps, Time now, bool* restarted) {
  count_received(RecordedTopic::kControl);
  if (steps != steps_) return reject(RecordedTopic::kControl, "START with another number of steps");
  Slot* slot = slot_for(RecordedTopic::kControl, k);
  if (slot == nullptr) return last_refusal_;
  if (restarted != nullptr) *restarted = slot->started;
  if (slot->started) reset(*slot, k);  // the learner runs trial k again (it was restarted): start the record over
  slot->started = true;
  last_used_ = now;
  return nullptr;
}

const char* LoggerKernel::abort(int k, const std::string& reason, Time now) {
  count_received(RecordedTopic::kControl);
  if (k < next_) return nullptr;  // already written or given up: nothing to do, nothing wrong
  Slot* slot = slot_for(RecordedTopic::kControl, k);
  if (slot == nullptr) return last_refusal_;
  slot->aborted = true;
  slot->abort_reason = reason;
  slot->closing_since = now;
  return nullptr;
}

void LoggerKernel::leave_out(Clock::duration gap) {
  for (Slot& slot : slots_) slot.closing_since += gap;
  latest_summary_at_ += gap;
  last_used_ += gap;
}

bool LoggerKernel::complete(int k) const {
  const Slot* slot = find(k);
  return slot != nullptr && slot->assembler->complete();
}

LoggerKernel::Slot* LoggerKernel::find(int k) {
  for (Slot& slot : slots_)
    if (slot.trial == k && !slot.writing) return &slot;
  return nullptr;
}

const LoggerKernel::Slot* LoggerKernel::find(int k) const {
  for (const Slot& slot : slots_)
    if (slot.trial == k && !slot.writing) return &slot;
  return nullptr;
}

LoggerKernel::Slot* LoggerKernel::ready(int k) {
  Slot* slot = find(k);
  return slot != nullptr && slot->has_summary && slot->assembler->complete() ? slot : nullptr;
}

std::string LoggerKernel::describe_missing(int k) const {
  const Slot* slot = find(k);
  if (slot == nullptr) return "every sample and the summary";
  std::string text;
  for (const Channel stream : kStreams) {
    const int n = slot->assembler->missing(stream);
    if (n == 0) continue;
    const int total = stream == Channel::kCommand ? steps_ : steps_ + 1;
    text += (text.empty() ? "" : ", ") + std::string(stream_name(stream)) + " " + std::to_string(n) + " of " +
            std::to_string(total);
  }
  if (!slot->has_summary) text += (text.empty() ? "" : ", ") + std::string("the summary");
  return text.empty() ? "nothing" : text;
}

void LoggerKernel::note_conflict(RecordedTopic topic, int k, std::uint32_t step) {
  if (!integrity_error_.empty()) return;
  integrity_error_ = std::string(topic_name(topic)) + ": trial " + std::to_string(k) + " step " + std::to_string(step) +
                     " differs from the sample already received";
}

std::string LoggerKernel::give_up(int k, const std::string& why) {
  Slot* slot = find(k);
  std::string reason = why + "; missing " + describe_missing(k);
  if (slot != nullptr && slot->aborted) reason += "; aborted by the learner: " + slot->abort_reason;
  report_.incomplete.push_back({k, reason});
  if (slot != nullptr) slot->trial = -1;
  if (next_ == k) next_ = k + 1;
  return reason;
}

bool LoggerKernel::can_write() const {
  const Slot* slot = find(next_);
  return next_ < trials_ && slot != nullptr && slot->has_summary && slot->assembler->complete();
}

LoggerKernel::Action LoggerKernel::poll(Time now) {
  if (next_ >= trials_) return {Action::kDone, next_, {}};
  const int k = next_;
  if (ready(k) != nullptr) return {Action::kWrite, k, {}};
  // Trial k cannot complete any more when it stayed incomplete for the grace period after its summary or its
  // ABORT, got neither within the grace period after a later trial's summary, or nothing at all has arrived
  // for the silence limit. Samples of trial k may still be on their way when later summaries arrive: topics
  // are not ordered with each other, and under load the per-step topics lag behind the control topic.
  const Slot* slot = find(k);
  const long grace_s = whole_seconds(kIncompleteGrace);
  std::string why;
  if (slot != nullptr && (slot->has_summary || slot->aborted)) {
    if (now - slot->closing_since <= kIncompleteGrace) return {Action::kWait, k, {}};
    why = "still incomplete " + std::to_string(grace_s) + " s after its " + (slot->aborted ? "ABORT" : "summary");
  } else if (latest_summary_ > k && now - latest_summary_at_ > kIncompleteGrace) {
    why = "no summary " + std::to_string(grace_s) + " s after that of trial " + std::to_string(latest_summary_);
  } else if (now - last_used_ > silence_) {
    // E.g. its summary was lost and the learner has finished: nothing more will come.
    why = "nothing received on any topic for " + std::to_string(whole_seconds(silence_)) + " s";
  } else {
    return {Action::kWait, k, {}};
  }
  return {Action::kGaveUp, k, give_up(k, why)};
}

LoggerKernel::Action LoggerKernel::poll_at_stop(Time now, Time drain_until) {
  if (next_ >= trials_) return {Action::kDone, next_, {}};
  const int k = next_;
  if (ready(k) != nullptr) return {Action::kWrite, k, {}};
  // A trial whose summary is in was complete at the learner: its last samples are still on their way.
  if (const Slot* slot = find(k); slot != nullptr && slot->has_summary && now < drain_until)
    return {Action::kWait, k, {}};
  for (const Slot& slot : slots_)
    if (slot.trial > k && !slot.writing && slot.has_summary && slot.assembler->complete())
      return {Action::kGaveUp, k, give_up(k, "incomplete when the logger stopped, with a later trial complete")};
  return {Action::kDone, k, {}};
}

std::vector<LoggerKernel::Report::NotRecorded> LoggerKernel::close_in_flight() {
  std::vector<int> in_flight;
  for (const Slot& slot : slots_)
    if (slot.trial >= next_) in_flight.push_back(slot.trial);
  std::sort(in_flight.begin(), in_flight.end());
  std::vector<Report::NotRecorded> closed;
  for (const int k : in_flight) {
    closed.push_back({k, "in flight when the logger stopped; missing " + describe_missing(k)});
    report_.incomplete.push_back(closed.back());
  }
  for (Slot& slot : slots_) slot.trial = -1;
  return closed;
}

LoggerKernel::Slot& LoggerKernel::begin_write() {
  Slot* slot = ready(next_);
  if (slot == nullptr) throw std::logic_error("trial " + std::to_string(next_) + " is not ready to be written");
  slot->writing = true;
  ++next_;  // from now on samples of the trial are refused
  return *slot;
}

LoggerKernel::Written LoggerKernel::prepare(Slot& slot) const {
  Written written;
  TrialRecord& record = slot.assembler->record();
  written.record = &record;
  written.summary = slot.summary;
  written.deadline_misses = slot.deadline_misses;
  if (slot.summary.trial != record.trial) throw std::logic_error("summary and record of different trials");
  record.surface_height = draw_trial_conditions(config_, desired_.front(), record.trial).surface_height;
  compute_impedance_error(reference_model_, record);
  // The m that came with each applied command must be the learner's m_k (a held command's is the step before's).
  // The record gets m_k itself, beside the u that was applied.
  if (slot.has_profile)
    for (std::size_t j = 0; j < record.feedforward.size(); ++j) {
      if (!slot.held[j] && record.feedforward[j] != slot.profile[j]) ++written.mismatches;
      record.feedforward[j] = slot.profile[j];
    }
  return written;
}

void LoggerKernel::end_write(Slot& slot, const Written& written) {
  report_.feedforward_mismatches += written.mismatches;
  ++report_.trials_written;
  slot.writing = false;
  slot.trial = -1;
}

}  // namespace mrlc
