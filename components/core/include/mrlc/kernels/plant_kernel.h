// The plant role's kernel: the simulated SCARA arm (38)-(40) with its surface, its encoders (A6) and the
// trial-to-trial fluctuation (A5), one control period per step. No DDS, no threads, no clock: the in-process
// runner (Experiment::run_trial) and the DDS plant (components/plant) drive the same object, so both run the
// same reset sequence and the same step code.
//
//   inputs   start_trial(k)   a trial starts (TrialControl START from the learner)
//            step(u)          the servo command u_k(j) (ServoCommand)
//   outputs  PlantOutput      x_hat_k(j) (joint_state), x_k(j) and f_k(j) (plant_state, plant_trace)
#pragma once

#include "mrlc/config.h"
#include "mrlc/disturbance.h"
#include "mrlc/measurement.h"
#include "mrlc/plant.h"
#include "mrlc/types.h"

namespace mrlc {

/// What the plant shows at step j of trial k.
struct PlantOutput {
  int trial = -1;
  int step = 0;
  Vec6 measured = Vec6::Zero();    ///< x_hat_k(j): the encoders' view
  Vec6 true_state = Vec6::Zero();  ///< x_k(j)
  Vec3 force_true = Vec3::Zero();  ///< f_k(j) [N]
};

class PlantKernel {
 public:
  explicit PlantKernel(const Config& config);

  /// The reset sequence of trial k: the arm to x^0 + sigma_k (7) on the surface of trial k (A4), the encoders
  /// and the fluctuation stream (A5) restarted; returns step 0.
  const PlantOutput& start_trial(int k);
  /// One period Delta under command u(j) (and the fluctuation of this step); returns step j + 1. Throws
  /// std::logic_error outside a trial (no start_trial, or step N reached).
  const PlantOutput& step(const Vec3& command);
  /// Why the state is not finite (the integration diverged), or nullptr: the DDS plant stops on it before
  /// publishing; the in-process runner records it and the analysis reports it (analysis.h).
  const char* non_finite() const;

  const PlantOutput& output() const { return output_; }
  /// Between trials: no start_trial yet, or step N reached.
  bool between_trials() const { return output_.trial < 0 || output_.step >= steps_; }
  int steps() const { return steps_; }
  double surface_height() const { return surface_height_; }
  double dt() const { return plant_.dt(); }
  const Plant& plant() const { return plant_; }

 private:
  void show();

  const Config config_;
  const int steps_;
  const Vec6 x0_;
  Plant plant_;
  JointSensor encoders_;
  Fluctuation fluctuation_;
  double surface_height_ = 0.0;
  PlantOutput output_;
};

}  // namespace mrlc
