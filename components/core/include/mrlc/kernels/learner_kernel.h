// The learner role's kernel: the trial sequence of a run (which trial comes next, under which m_k), the
// assembly of the trial's samples, and between trials the impedance error (48), the summary with p_bar (16)
// and m_{k+1} by the configured law ((11), the trajectory-ILC baseline, none, or the model-based law).
// No DDS, no threads, no clock: the in-process runner (Experiment) and the DDS learner (components/learner)
// call the same object. The DDS learner adds what needs a clock or a file: waiting for the peers, the
// logger and the samples, and the pending and committed state of the run (run_files.h).
//
//   inputs   resume(k, m_k)          a run continued from its committed state (learner_state.csv)
//            start_trial()           trial k starts: returns m_k (FeedforwardProfile, then START(k))
//            assembler()             the trial's samples x_hat_k(j), f_hat_k(j), x_k(j), f_k(j) (plant_trace,
//                                    force_trace), each accepted once, a differing repeat a conflict
//            finish_trial()          every sample of the trial is in (or the in-process runner's record)
//   outputs  LearnerOutcome          the trial's summary (TrialSummary) and m_{k+1}, or why they must not
//                                    leave this process (a non-finite value computed from finite samples)
//
// Only measured signals enter the learning; the true state and force enter the summary's true-error and
// contact columns only.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mrlc/config.h"
#include "mrlc/learning.h"
#include "mrlc/model_based_law.h"
#include "mrlc/reference_model.h"
#include "mrlc/sample_checks.h"
#include "mrlc/trial_assembly.h"
#include "mrlc/trial_record.h"
#include "mrlc/types.h"

namespace mrlc {

/// Why neither the summary nor m_{k+1} of trial k may be published or saved: the DDS learner stops on it;
/// the in-process runner records the trial and warns.
struct LearnerRefusal {
  enum class Why {
    kNone,
    kNonFiniteSummary,  ///< a figure of the summary, computed from finite samples
    kNonFiniteUpdate,   ///< m_{k+1}, by the learning update
  };
  Why why = Why::kNone;
  int trial = -1;          ///< k
  const char* found = "";  ///< what the sample checks found ("a non-finite value (nan or inf)")

  explicit operator bool() const { return why != Why::kNone; }
  /// "trial 3: its summary holds ..., computed from finite samples", "trial 3: the learning update produced
  /// ... in m_4"; empty for kNone.
  std::string message() const;
};

struct LearnerOutcome {
  TrialSummary summary;
  const FeedforwardProfile* next = nullptr;  ///< m_{k+1}: the profile of the next trial
  LearnerRefusal refused;                    ///< Why::kNone, or why neither may leave this process
};

class LearnerKernel {
 public:
  explicit LearnerKernel(const Config& config);

  /// A run continued at trial k with m_k. Throws std::invalid_argument for a trial outside 0..trials or a
  /// profile that is not N finite steps (a state file that does not belong to this configuration).
  void resume(int next_trial, const FeedforwardProfile& profile);
  /// The trial start_trial() starts next, and its m_k.
  int next_trial() const { return next_trial_; }
  const FeedforwardProfile& profile() const { return m_; }
  /// Every configured trial has been finished.
  bool done() const { return next_trial_ >= trials_; }
  /// A trial started and not finished.
  bool in_trial() const { return in_trial_; }

  /// Starts trial next_trial(): its samples are assembled from now on. Returns m_k. Throws std::logic_error
  /// when a trial is already running or the run is done.
  const FeedforwardProfile& start_trial();
  /// The running trial's samples go here (TrialAssembler::add_*, dds::add_chunk).
  TrialAssembler& assembler() { return assembler_; }
  const TrialAssembler& assembler() const { return assembler_; }
  /// Samples the running trial still lacks, over every stream, and the same in words ("3 forces, ...").
  int missing() const;
  std::string describe_missing() const;

  /// The running trial is complete (std::logic_error if not): w_hat (48), the summary, m_{k+1}; the next
  /// trial is k + 1 under m_{k+1}.
  LearnerOutcome finish_trial();
  /// The same for a record of the running trial filled elsewhere (the in-process runner's plant and servo).
  LearnerOutcome finish_trial(TrialRecord& record);

  // The mathematics between two trials, on any record.
  /// w_hat_k(j) of (48) from the measured signals of a record.
  void compute_impedance_error(TrialRecord& record) const;
  TrialSummary summarise(const TrialRecord& record) const;
  /// m_{k+1} from m_k and the trial's measured signals, by the configured law: (11) on the impedance error
  /// (MRLC), on the tracking error x_d(j+1) - x_hat(j+1) (the trajectory-ILC baseline), no learning, or the
  /// model-based law (which holds its own model of the plant).
  void learn(const TrialRecord& record, const FeedforwardProfile& current, FeedforwardProfile& next) const;

  const LearningLaw& learning_law() const { return learning_; }
  const ReferenceModel& reference_model() const { return reference_model_; }
  const std::vector<Vec6>& desired() const { return desired_; }  ///< x_d(j), j = 0..N
  int steps() const { return steps_; }
  int trials() const { return trials_; }

 private:
  const LearningConfig::Law law_;
  std::shared_ptr<const ModelBasedLaw> model_based_;  // learning.law: model_based only (pure: copies share it)
  const int steps_;
  const int trials_;
  const SampleChecks checks_;
  ReferenceModel reference_model_;
  std::vector<Vec6> desired_;
  LearningLaw learning_;  // on the nominal arm of the configuration: the model the controller believes
  TrialAssembler assembler_;
  int next_trial_ = 0;
  bool in_trial_ = false;
  FeedforwardProfile m_, next_;
};

}  // namespace mrlc
