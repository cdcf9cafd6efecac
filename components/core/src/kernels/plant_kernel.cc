#include "mrlc/kernels/plant_kernel.h"

#include <stdexcept>

#include "mrlc/plant.h"
#include "mrlc/reference_trajectory.h"
#include "mrlc/sample_checks.h"

namespace mrlc {

namespace {

std::unique_ptr<PhysicsEngine> analytic_engine(const Config& config) {
  if (config.plant.engine != PlantConfig::Engine::kAnalytic)
    throw std::invalid_argument("plant.engine is not analytic: the engine comes from make_physics_engine");
  return std::make_unique<Plant>(config.plant, config.surface, config.task.control_period_s());
}

}  // namespace

PlantKernel::PlantKernel(const Config& config) : PlantKernel(config, analytic_engine(config)) {}

PlantKernel::Parameters PlantKernel::Parameters::of(const Config& config) {
  Parameters p;
  p.trials = config.experiment.trials;
  p.steps = config.task.steps;
  p.dt = config.task.control_period_s();
  p.x0 = ReferenceTrajectory(config.task).at_step(0).state();
  p.conditions = TrialConditionsConfig::of(config);
  p.measurement = config.measurement;
  return p;
}

PlantKernel::PlantKernel(const Config& config, std::unique_ptr<PhysicsEngine> engine)
    : parameters_(Parameters::of(config)),
      engine_(std::move(engine)),
      encoders_(parameters_.measurement, parameters_.dt),
      fluctuation_(parameters_.conditions.disturbance.fluctuation_bound) {
  if (!engine_) throw std::invalid_argument("PlantKernel: no physics engine");
}

PlantKernel::PlantKernel(const PlantKernel& other)
    : parameters_(other.parameters_),
      engine_(other.engine_->clone()),
      encoders_(other.encoders_),
      fluctuation_(other.fluctuation_),
      surface_height_(other.surface_height_),
      output_(other.output_),
      last_started_(other.last_started_),
      held_command_(other.held_command_),
      held_feedforward_(other.held_feedforward_) {}

const char* to_string(PlantRefusal refusal) {
  switch (refusal) {
    case PlantRefusal::kNone:
      return "accepted";
    case PlantRefusal::kStartBeyondTrials:
      return "START of a trial beyond the configured trials";
    case PlantRefusal::kStartOtherLength:
      return "START with another number of steps";
    case PlantRefusal::kStartDuringTrial:
      return "START while a trial is in progress";
    case PlantRefusal::kStartNotAfterLast:
      return "START of a trial not after the last one";
    case PlantRefusal::kCommandOutOfOrder:
      return "command out of order";
  }
  return "?";
}

PlantRefusal PlantKernel::start(std::uint32_t trial, std::uint32_t num_steps) {
  // Only the START the plant can follow: the next trial, between trials, of the configured length.
  if (trial >= static_cast<std::uint32_t>(parameters_.trials)) return PlantRefusal::kStartBeyondTrials;
  if (num_steps != static_cast<std::uint32_t>(parameters_.steps)) return PlantRefusal::kStartOtherLength;
  if (!between_trials()) return PlantRefusal::kStartDuringTrial;
  if (last_started_ >= 0 && static_cast<int>(trial) <= last_started_) return PlantRefusal::kStartNotAfterLast;
  start_trial(static_cast<int>(trial));
  return PlantRefusal::kNone;
}

PlantRefusal PlantKernel::command(std::uint32_t trial, std::uint32_t step, const Vec3& u, const Vec3& m) {
  if (!awaits_command() || static_cast<int>(trial) != output_.trial || static_cast<int>(step) != output_.step)
    return PlantRefusal::kCommandOutOfOrder;
  held_command_ = u;
  held_feedforward_ = m;
  return PlantRefusal::kNone;
}

const PlantOutput& PlantKernel::start_trial(int k) {
  const TrialConditions conditions = draw_trial_conditions(parameters_.conditions, parameters_.x0, k);
  surface_height_ = conditions.surface_height;
  engine_->reset(conditions.initial_state, conditions.surface_height);
  encoders_.reset();
  fluctuation_.reset(parameters_.conditions.seed, k);
  output_.trial = k;
  output_.step = 0;
  last_started_ = k;
  held_command_.setZero();
  held_feedforward_.setZero();
  show();
  return output_;
}

const PlantOutput& PlantKernel::step(const Vec3& command) {
  if (between_trials()) throw std::logic_error("PlantKernel::step outside a trial");
  engine_->step(command, fluctuation_.next());
  ++output_.step;
  show();
  return output_;
}

const char* PlantKernel::non_finite() const {
  // The encoders read the true state, so it and the engine's force are what can go wrong.
  if (const char* why = non_finite_error(output_.true_state.data(), kState)) return why;
  return non_finite_error(output_.force_true.data(), kJoints);
}

void PlantKernel::show() {
  output_.true_state = engine_->state();
  output_.force_true = engine_->contact_force();
  output_.measured = encoders_.measure(engine_->state()).state();
}

}  // namespace mrlc
