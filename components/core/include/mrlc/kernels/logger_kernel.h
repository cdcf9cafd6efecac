// The logger role's kernel: assembles each trial of a run from samples that arrive in any order, from
// several writers, several trials at once; says when the next trial can be written (its record whole and
// its summary in) and when it must be given up; prepares what is written (w_hat (48) from the measured
// signals, the learner's m_k beside the applied u). No DDS, no threads, no clock: time is an input (the
// `now` of each call), so the give-up policy is tested without waiting. The DDS logger (components/logger)
// binds it to its readers, writes the trials it hands out (TrialFiles) and publishes its progress.
//
//   inputs   chunk(topic, k, now, add)        a trace chunk of trial k (plant_trace, force_trace); `add`
//                                              puts it into the trial's assembler (dds::add_chunk)
//            take_traces(record, now)          the in-process runner's whole trial at once
//            profile(k, m_k, now)              the learner's feedforward of trial k
//            summary(s, deadline_misses, now)  the learner's summary of trial s.trial
//            start(k, steps, now)              START(k); a second START(k) starts its record over
//            end(k)                            END(k): counted only
//            abort(k, reason, now)             ABORT(k)
//            leave_out(gap)                    this process did not run for gap (SIGSTOP, a suspended VM)
//   outputs  poll(now) / poll_at_stop(now)     what the logger does next: write trial k (begin_write,
//                                              prepare, end_write), trial k given up, wait, done
//            next_trial()                      the trials before it are written or given up
//            report()                          samples received and rejected per topic, trials written,
//                                              trials not recorded and why, m_k mismatches
//            integrity_error()                 a second, different sample for the same steps: two writers
// Each input returns nullptr if the sample was used, else why it was rejected (counted in report()).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mrlc/config.h"
#include "mrlc/learning.h"
#include "mrlc/reference_model.h"
#include "mrlc/sample_checks.h"
#include "mrlc/trial_assembly.h"
#include "mrlc/trial_record.h"
#include "mrlc/types.h"

namespace mrlc {

/// The topics the logger reads.
enum class RecordedTopic : std::size_t { kPlantTrace, kForceTrace, kFeedforward, kSummary, kControl };
constexpr std::size_t kRecordedTopics = 5;
/// "plant_trace", "force_trace", "feedforward", "trial_summary", "trial_control".
const char* topic_name(RecordedTopic topic);

class LoggerKernel {
 public:
  using Clock = std::chrono::steady_clock;
  using Time = Clock::time_point;

  /// What the kernel received, rejected and wrote (metadata.yaml).
  struct Report {
    struct Counts {
      std::uint64_t received = 0;
      std::uint64_t rejected = 0;
    };
    struct NotRecorded {
      int trial = 0;
      std::string reason;
    };
    std::array<Counts, kRecordedTopics> counts{};
    int trials_written = 0;
    std::vector<NotRecorded> incomplete;       ///< trials given up or in flight at a stop, in order
    std::uint64_t feedforward_mismatches = 0;  ///< steps where the servo's m_k(j) differs from the published m_k
  };

  /// Trials assembled at the same time (normally two at most: the one being closed and the next).
  static constexpr std::size_t kSlots = 4;
  /// How long a trial may stay incomplete after its summary (or its ABORT), or without its summary after a
  /// later trial's, before it is given up.
  static constexpr Clock::duration kIncompleteGrace = std::chrono::seconds(5);

  /// first_trial: where a resumed run continues (0 for a new run); silence: nothing received on any topic for
  /// this long gives the trial waited for up (the learner's stall timeout is the same); now: the start.
  LoggerKernel(const Config& config, int first_trial, Clock::duration silence, Time now);

  /// One trial being assembled; slots and their buffers are reused from trial to trial.
  struct Slot {
    int trial = -1;        ///< -1: free
    bool writing = false;  ///< handed out by begin_write: inputs leave it alone
    std::unique_ptr<TrialAssembler> assembler;
    std::vector<char> held;  ///< per command step: the plant held the last command (realtime, late)
    bool started = false;
    bool has_summary = false;
    TrialSummary summary;
    std::uint32_t deadline_misses = 0;
    bool has_profile = false;
    FeedforwardProfile profile;  ///< m_k as the learner published it
    bool aborted = false;
    std::string abort_reason;
    Time closing_since{};  ///< when the summary or the ABORT arrived
  };

  /// A trace chunk of trial k: `add(TrialAssembler&, std::vector<char>& held)` adds it to the trial's
  /// assembler (and the held flags of its steps, for a plant_trace) and returns the assembler's verdict.
  template <class Add>
  const char* chunk(RecordedTopic topic, int trial, std::uint32_t step, Time now, Add&& add) {
    count_received(topic);
    Slot* slot = slot_for(topic, trial);
    if (slot == nullptr) return last_refusal_;
    const TrialAssembler::Verdict verdict = add(*slot->assembler, slot->held);
    if (verdict == TrialAssembler::Verdict::kConflict) note_conflict(topic, trial, step);
    if (verdict != TrialAssembler::Verdict::kAccepted) return reject(topic, describe(verdict));
    last_used_ = now;
    return nullptr;
  }
  /// The traces of a whole trial as one process has them (mrlc_inprocess, which records through this kernel
  /// as the DDS logger does): every measured and true state, force and command of `record`, each stream
  /// checked whole by the trial's assembler before any of it is used, as a chunk is. nullptr, or the refusal.
  const char* take_traces(const TrialRecord& record, Time now);
  /// A sample refused before it reached the kernel (another robot, a malformed chunk): counted here.
  const char* refused(RecordedTopic topic, const char* why);

  const char* profile(int trial, const FeedforwardProfile& m, Time now);
  const char* summary(const TrialSummary& summary, std::uint32_t deadline_misses, Time now);
  /// restarted (if given): set when trial k had started already (its record starts over).
  const char* start(int trial, int steps, Time now, bool* restarted = nullptr);
  const char* abort(int trial, const std::string& reason, Time now);
  /// END(k): counted; the trial closes with its summary.
  const char* end(int /*trial*/) {
    count_received(RecordedTopic::kControl);
    return nullptr;
  }
  void leave_out(Clock::duration gap);
  /// The silence limit counts from now (the waiting for peers before trial 0 is no silence).
  void restart_silence(Time now) { last_used_ = now; }

  /// Whether the trial of a sample is being assembled and complete (the DDS logger wakes its loop on it).
  bool complete(int trial) const;

  struct Action {
    enum Kind { kWrite, kGaveUp, kWait, kDone } kind = kWait;
    int trial = -1;
    std::string reason;  ///< kGaveUp: why, and what it lacked
  };
  /// Trial next_trial() is ready to be written: its record is complete and its summary in.
  bool can_write() const;
  /// The run goes on: write trial next_trial() if it is ready, give it up if it cannot complete any more
  /// (already done when this returns kGaveUp), else wait; kDone after the last trial.
  Action poll(Time now);
  /// The logger stops: write what is ready, in order; wait (until drain_until) for a trial whose summary is
  /// in; give up a trial that stands before a complete one; kDone when nothing more can be written.
  Action poll_at_stop(Time now, Time drain_until);
  /// After poll_at_stop's kDone: the trials still in flight, reported as not recorded (also returned).
  std::vector<Report::NotRecorded> close_in_flight();

  /// Writing trial next_trial() (poll said kWrite): from begin_write on, its samples are refused and the
  /// inputs do not touch its slot, so prepare() and the file writes may run without the caller's lock.
  Slot& begin_write();
  struct Written {
    TrialRecord* record = nullptr;
    TrialSummary summary;
    std::uint32_t deadline_misses = 0;
    std::uint64_t mismatches = 0;  ///< steps whose applied m_k(j) was not the published one
  };
  /// The record to write: the trial's surface height, w_hat (48), the published m_k beside the applied u.
  Written prepare(Slot& slot) const;
  void end_write(Slot& slot, const Written& written);

  int next_trial() const { return next_; }
  int trials() const { return trials_; }
  /// What trial k still lacks, e.g. "force 3 of 721, servo_command 720 of 720, the summary".
  std::string describe_missing(int trial) const;
  const Report& report() const { return report_; }
  const std::string& integrity_error() const { return integrity_error_; }
  /// The reason of the latest rejection (for the caller's log).
  const char* last_refusal() const { return last_refusal_; }

 private:
  void count_received(RecordedTopic topic) { ++report_.counts[static_cast<std::size_t>(topic)].received; }
  const char* reject(RecordedTopic topic, const char* why);
  Slot* slot_for(RecordedTopic topic, int trial);
  void reset(Slot& slot, int trial);
  Slot* find(int trial);
  const Slot* find(int trial) const;
  Slot* ready(int trial);
  void note_conflict(RecordedTopic topic, int trial, std::uint32_t step);
  std::string give_up(int trial, const std::string& why);

  const Config config_;
  const int steps_;
  const int trials_;
  const SampleChecks checks_;
  const ReferenceModel reference_model_;
  const Clock::duration silence_;
  std::vector<Vec6> desired_;
  const FeedforwardProfile no_feedforward_;  ///< begin()'s placeholder: the commands carry the m_k(j) used
  std::array<Slot, kSlots> slots_;
  int next_ = 0;              ///< the next trial to write; earlier ones are closed
  int latest_summary_ = -1;   ///< the latest trial whose summary arrived
  Time latest_summary_at_{};  ///< when it arrived
  Time last_used_{};          ///< the latest sample used, of any topic
  std::string integrity_error_;
  const char* last_refusal_ = nullptr;
  Report report_;
};

}  // namespace mrlc
