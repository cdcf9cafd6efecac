#include "mrlc/experiment.h"

#include <algorithm>
#include <cmath>

#include "mrlc/model_based_law.h"

namespace mrlc {

void TrialRecord::resize(int steps) {
  const auto n = static_cast<std::size_t>(steps);
  desired.resize(n + 1);
  true_state.resize(n + 1);
  measured.resize(n + 1);
  force_true.resize(n + 1);
  force_measured.resize(n + 1);
  command.resize(n);
  feedforward.resize(n);
  impedance_error.resize(n);
}

Experiment::Experiment(const Config& config)
    : config_(config),
      reference_model_(ReferenceModel::make(config.reference_model, config.task.control_period_s())),
      plant_(config),
      force_noise_(config.force_noise, config.task.control_period_s()),
      servo_(config),
      learning_(config.learning, plant_.plant().model(), config.task.control_period_s(), config.task.steps) {}

void Experiment::run_trial(int trial, const FeedforwardProfile& feedforward, TrialRecord& record) {
  const int N = steps();
  record.resize(N);
  record.trial = trial;
  const PlantOutput* out = &plant_.start_trial(trial);
  record.surface_height = plant_.surface_height();
  force_noise_.reset(config_.experiment.seed, trial);
  servo_.set_profile(trial, feedforward);

  for (int j = 0; j <= N; ++j) {
    const auto s = static_cast<std::size_t>(j);
    record.desired[s] = desired()[s];
    record.true_state[s] = out->true_state;
    record.force_true[s] = out->force_true;
    record.measured[s] = out->measured;
    record.force_measured[s] = force_noise_.apply(record.force_true[s]);
    if (j == N) break;  // x(N) closes the last impedance error; no command at N
    const ServoOutput command = servo_.command(j, record.measured[s]);
    record.feedforward[s] = command.feedforward;
    record.command[s] = command.command;
    out = &plant_.step(command.command);
  }
  compute_impedance_error(record);
}

void Experiment::compute_impedance_error(TrialRecord& record) const {
  for (std::size_t j = 0; j < record.impedance_error.size(); ++j)
    record.impedance_error[j] = impedance_error(reference_model_, record.desired[j], record.desired[j + 1],
                                                record.measured[j], record.measured[j + 1], record.force_measured[j]);
}

TrialSummary Experiment::summarise(const TrialRecord& record) const {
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

void Experiment::learn(const TrialRecord& record, const FeedforwardProfile& current, FeedforwardProfile& next) const {
  switch (config_.learning.law) {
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
      if (!ModelBasedLaw(config_).update(record, current, next)) next = current;
      break;
  }
}

Config nominal(const Config& config) {
  Config clean = config;
  clean.force_noise.clear();
  clean.disturbance = DisturbanceConfig{};
  clean.disturbance.fluctuation_bound.setZero();
  clean.disturbance.initial_position_error.setZero();
  clean.disturbance.initial_velocity_error.setZero();
  clean.surface.height_variation_m = 0.0;
  clean.measurement.encoder_quantisation = false;
  clean.measurement.velocity = MeasurementConfig::Velocity::kTrue;
  return clean;
}

}  // namespace mrlc
