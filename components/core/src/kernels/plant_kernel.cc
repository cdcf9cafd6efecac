#include "mrlc/kernels/plant_kernel.h"

#include <stdexcept>

#include "mrlc/reference_trajectory.h"
#include "mrlc/sample_checks.h"

namespace mrlc {

PlantKernel::PlantKernel(const Config& config)
    : config_(config),
      steps_(config.task.steps),
      x0_(ReferenceTrajectory(config.task).at_step(0).state()),
      plant_(config.plant, config.surface, config.task.control_period_s()),
      encoders_(config.measurement, config.task.control_period_s()),
      fluctuation_(config.disturbance.fluctuation_bound) {}

const PlantOutput& PlantKernel::start_trial(int k) {
  const TrialConditions conditions = draw_trial_conditions(config_, x0_, k);
  surface_height_ = conditions.surface_height;
  plant_.reset(conditions.initial_state, conditions.surface_height);
  encoders_.reset();
  fluctuation_.reset(config_.experiment.seed, k);
  output_.trial = k;
  output_.step = 0;
  show();
  return output_;
}

const PlantOutput& PlantKernel::step(const Vec3& command) {
  if (between_trials()) throw std::logic_error("PlantKernel::step outside a trial");
  plant_.step(command, fluctuation_.next());
  ++output_.step;
  show();
  return output_;
}

const char* PlantKernel::non_finite() const { return non_finite_error(plant_.state().data(), kState); }

void PlantKernel::show() {
  output_.true_state = plant_.state();
  output_.force_true = plant_.contact_force();
  output_.measured = encoders_.measure(plant_.state()).state();
}

}  // namespace mrlc
