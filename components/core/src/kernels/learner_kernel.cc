#include "mrlc/kernels/learner_kernel.h"

#include <algorithm>
#include <stdexcept>

#include "mrlc/model_based_law.h"
#include "mrlc/reference_trajectory.h"
#include "mrlc/scara.h"

namespace mrlc {

namespace {

using Stream = TrialAssembler::Stream;

std::vector<Vec6> reference_states(const TaskConfig& task) {
  const ReferenceTrajectory trajectory(task);
  std::vector<Vec6> desired(static_cast<std::size_t>(task.steps) + 1);
  for (std::size_t j = 0; j < desired.size(); ++j) desired[j] = trajectory.at_step(static_cast<int>(j)).state();
  return desired;
}

}  // namespace

std::string LearnerRefusal::message() const {
  const std::string k = std::to_string(trial);
  switch (why) {
    case Why::kNone:
      return "";
    case Why::kNonFiniteSummary:
      return "trial " + k + ": its summary holds " + found + ", computed from finite samples";
    case Why::kNonFiniteUpdate:
      return "trial " + k + ": the learning update produced " + found + " in m_" + std::to_string(trial + 1);
  }
  return "?";
}

LearnerKernel::LearnerKernel(const Config& config)
    : law_(config.learning.law),
      model_based_(law_ == LearningConfig::Law::kModelBased ? std::make_shared<const ModelBasedLaw>(config) : nullptr),
      steps_(config.task.steps),
      trials_(config.experiment.trials),
      checks_(config.plant),
      reference_model_(ReferenceModel::make(config.reference_model, config.task.control_period_s())),
      desired_(reference_states(config.task)),
      learning_(config.learning, ScaraModel(config.plant), config.task.control_period_s(), config.task.steps),
      assembler_(config.task.steps, {Stream::kJointState, Stream::kForce, Stream::kPlantState}),
      m_(learning_.initial_profile()) {}

void LearnerKernel::resume(int next_trial, const FeedforwardProfile& profile) {
  if (in_trial_) throw std::logic_error("LearnerKernel::resume during trial " + std::to_string(next_trial_));
  if (next_trial < 0 || next_trial > trials_)
    throw std::invalid_argument("cannot resume at trial " + std::to_string(next_trial) + " of a run of " +
                                std::to_string(trials_) + " trials");
  if (static_cast<int>(profile.size()) != steps_)
    throw std::invalid_argument("cannot resume with a profile of " + std::to_string(profile.size()) +
                                " steps: the task has " + std::to_string(steps_));
  if (const char* why = checks_.profile(profile))
    throw std::invalid_argument(std::string("cannot resume with a profile that holds ") + why);
  next_trial_ = next_trial;
  m_ = profile;
}

const FeedforwardProfile& LearnerKernel::start_trial() {
  if (in_trial_) throw std::logic_error("trial " + std::to_string(next_trial_) + " started twice");
  if (done()) throw std::logic_error("every trial of the run is done");
  assembler_.begin(next_trial_, desired_, m_);
  in_trial_ = true;
  return m_;
}

int LearnerKernel::missing() const {
  return assembler_.missing(Stream::kJointState) + assembler_.missing(Stream::kForce) +
         assembler_.missing(Stream::kPlantState);
}

std::string LearnerKernel::describe_missing() const {
  return std::to_string(assembler_.missing(Stream::kJointState)) + " joint states, " +
         std::to_string(assembler_.missing(Stream::kForce)) + " forces, " +
         std::to_string(assembler_.missing(Stream::kPlantState)) + " plant states";
}

LearnerOutcome LearnerKernel::finish_trial() {
  if (!in_trial_ || !assembler_.complete())
    throw std::logic_error("trial " + std::to_string(next_trial_) + " finished before its samples are all in (" +
                           describe_missing() + " missing)");
  return finish_trial(assembler_.record());
}

LearnerOutcome LearnerKernel::finish_trial(TrialRecord& record) {
  if (!in_trial_) throw std::logic_error("no trial to finish: start_trial() first");
  if (record.trial != next_trial_)
    throw std::logic_error("the record of trial " + std::to_string(record.trial) + " given for trial " +
                           std::to_string(next_trial_));
  const int k = next_trial_;
  compute_impedance_error(record);
  LearnerOutcome outcome;
  outcome.summary = summarise(record);
  learn(record, m_, next_);
  if (const char* why = checks_.summary(outcome.summary))
    outcome.refused = {LearnerRefusal::Why::kNonFiniteSummary, k, why};
  else if (const char* bad = checks_.profile(next_))
    outcome.refused = {LearnerRefusal::Why::kNonFiniteUpdate, k, bad};
  m_.swap(next_);
  next_trial_ = k + 1;
  in_trial_ = false;
  outcome.next = &m_;
  return outcome;
}

void LearnerKernel::compute_impedance_error(TrialRecord& record) const {
  mrlc::compute_impedance_error(reference_model_, record);
}

TrialSummary LearnerKernel::summarise(const TrialRecord& record) const {
  TrialSummary summary;
  summary.trial = record.trial;
  const int N = record.steps();
  for (int j = 0; j < N; ++j) {
    const auto s = static_cast<std::size_t>(j);
    summary.w_inf = summary.w_inf.cwiseMax(impedance_error_2(record.impedance_error[s]).cwiseAbs());
    const Vec6 w_true = impedance_error(reference_model_, record.desired[s], record.desired[s + 1],
                                        record.true_state[s], record.true_state[s + 1], record.force_true[s]);
    summary.w_true_inf = summary.w_true_inf.cwiseMax(impedance_error_2(w_true).cwiseAbs());
    summary.e_inf = summary.e_inf.cwiseMax((position(record.desired[s]) - position(record.measured[s])).cwiseAbs());
    const double f1 = record.force_true[s][0];
    summary.f_max = std::max(summary.f_max, f1);
    if (f1 > 0.0) {
      if (summary.contact_first_step < 0) summary.contact_first_step = j;
      summary.contact_last_step = j;
    }
  }
  summary.p_bar = learning_.p_bar(record.measured);
  return summary;
}

void LearnerKernel::learn(const TrialRecord& record, const FeedforwardProfile& current,
                          FeedforwardProfile& next) const {
  switch (law_) {
    case LearningConfig::Law::kModelReference:
      learning_.update(record.measured, record.impedance_error, current, next);
      break;
    case LearningConfig::Law::kTrajectory: {
      // The error m(j) acts on first: x_d(j+1) - x_hat(j+1), with the same gains L = [L1, L2].
      std::vector<Vec6> tracking_error(record.impedance_error.size());
      for (std::size_t j = 0; j < tracking_error.size(); ++j)
        tracking_error[j] = record.desired[j + 1] - record.measured[j + 1];
      learning_.update(record.measured, tracking_error, current, next);
      break;
    }
    case LearningConfig::Law::kNone:
      next = current;
      break;
    case LearningConfig::Law::kModelBased:
      // The learner's own model of the closed loop chooses m_{k+1} (model_based_law.h); if it finds no
      // finite update, m stays as it is.
      if (!model_based_->update(record, current, next)) next = current;
      break;
  }
}

}  // namespace mrlc
