#include "mrlc/disturbance.h"

namespace mrlc {

TrialConditions draw_trial_conditions(const TrialConditionsConfig& config, const Vec6& x0, int trial) {
  const auto k = static_cast<std::uint64_t>(trial);
  Random initial = Random::for_trial(config.seed, Stream::kInitialState, k);
  TrialConditions conditions;
  conditions.initial_state = x0;
  for (int i = 0; i < kJoints; ++i) {
    conditions.initial_state[i] += config.disturbance.initial_position_error[i] * initial.symmetric();
    conditions.initial_state[i + kJoints] += config.disturbance.initial_velocity_error[i] * initial.symmetric();
  }
  Random height = Random::for_trial(config.seed, Stream::kSurfaceHeight, k);
  conditions.surface_height = config.surface.height_m + config.surface.height_variation_m * height.symmetric();
  return conditions;
}

}  // namespace mrlc
