#include "mrlc/experiment.h"

#include <stdexcept>
#include <string>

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
      model_(config.plant, config.surface, config.task.control_period_s()),
      plant_(config),
      force_sensor_(ConfiguredForceNoise(config), config.task.steps),
      servo_(config),
      learner_(config) {}

Experiment::Experiment(const Config& config, std::unique_ptr<PhysicsEngine> engine)
    : config_(config),
      model_(config.plant, config.surface, config.task.control_period_s()),
      plant_(config, std::move(engine)),
      force_sensor_(ConfiguredForceNoise(config), config.task.steps),
      servo_(config),
      learner_(config) {}

void Experiment::run_trial(int trial, const FeedforwardProfile& feedforward, TrialRecord& record) {
  const int N = steps();
  record.resize(N);
  record.trial = trial;
  // Through the plant's lockstep protocol, as the DDS plant takes the learner's START and the servo's commands.
  if (const PlantRefusal why = plant_.start(static_cast<std::uint32_t>(trial), static_cast<std::uint32_t>(N));
      why != PlantRefusal::kNone)
    throw std::logic_error("trial " + std::to_string(trial) + ": the plant refuses its START: " + to_string(why));
  const PlantOutput* out = &plant_.output();
  record.surface_height = plant_.surface_height();
  servo_.set_profile(trial, feedforward);

  for (int j = 0; j <= N; ++j) {
    const auto s = static_cast<std::size_t>(j);
    record.desired[s] = desired()[s];
    record.true_state[s] = out->true_state;
    record.force_true[s] = out->force_true;
    record.measured[s] = out->measured;
    (void)force_sensor_.measure(trial, j, &record.force_true[s], 1, &record.force_measured[s]);  // in order
    if (j == N) break;  // x(N) closes the last impedance error; no command at N
    const ServoOutput command = servo_.command(j, record.measured[s]);
    record.feedforward[s] = command.feedforward;
    record.command[s] = command.command;
    if (const PlantRefusal why = plant_.command(static_cast<std::uint32_t>(trial), static_cast<std::uint32_t>(j),
                                                command.command, command.feedforward);
        why != PlantRefusal::kNone)
      throw std::logic_error("trial " + std::to_string(trial) + " step " + std::to_string(j) +
                             ": the plant refuses the servo's command: " + to_string(why));
    out = &plant_.advance();
    if (const std::string fault = plant_.engine_fault(); !fault.empty())
      throw EngineFault("trial " + std::to_string(trial) + " step " + std::to_string(j + 1) + ": the " +
                        plant_.engine().name() + " engine: " + fault);
  }
  compute_impedance_error(record);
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
