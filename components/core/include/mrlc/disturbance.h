// Trial-to-trial non-repeatability: initial-state error sigma_k (A4)/(7), dynamics fluctuation d_k (A5),
// and the unknown surface height x_s, which may move from trial to trial. Each is drawn from its own seeded
// stream of (seed, trial), so whichever component owns it reproduces the in-process run exactly.
#pragma once

#include <cstdint>

#include "mrlc/config.h"
#include "mrlc/random.h"
#include "mrlc/types.h"

namespace mrlc {

struct TrialConditions {
  Vec6 initial_state;     ///< x_k(0) = x^0 + sigma_k
  double surface_height;  ///< x_s of trial k [m]
};

/// What the draws of a trial depend on: the run's seed, the disturbance and the surface sections.
struct TrialConditionsConfig {
  std::uint64_t seed = 1;  ///< experiment.seed
  DisturbanceConfig disturbance;
  SurfaceConfig surface;
  static TrialConditionsConfig of(const Config& config) {
    return {config.experiment.seed, config.disturbance, config.surface};
  }
};

/// Draws the initial state and the surface height of trial k.
TrialConditions draw_trial_conditions(const TrialConditionsConfig& config, const Vec6& x0, int trial);
inline TrialConditions draw_trial_conditions(const Config& config, const Vec6& x0, int trial) {
  return draw_trial_conditions(TrialConditionsConfig::of(config), x0, trial);
}

/// d_k(j): uniform in +-epsilon_d per joint, one draw per control step.
class Fluctuation {
 public:
  explicit Fluctuation(const Vec3& bound) : bound_(bound) {}
  void reset(std::uint64_t seed, int trial) {
    random_ = Random::for_trial(seed, Stream::kFluctuation, static_cast<std::uint64_t>(trial));
  }
  Vec3 next() {
    if (bound_.isZero()) return Vec3::Zero();
    // One statement per draw: the order of evaluation of function arguments is unspecified in C++.
    Vec3 d;
    for (int i = 0; i < kJoints; ++i) d[i] = bound_[i] * random_.symmetric();
    return d;
  }

 private:
  Vec3 bound_;
  Random random_;
};

}  // namespace mrlc
