// One MRLC experiment in a single process: the plant, its sensors, the servo and the learner of one robot,
// trial after trial, with no middleware. The plant and the servo are the role kernels the DDS processes
// run (kernels/plant_kernel.h, kernels/servo_kernel.h), and the force noise and the learning law the same
// objects: the in-process and the distributed run execute the same step code in the same order, which is
// what makes their results equal bit for bit.
#pragma once

#include <vector>

#include "mrlc/config.h"
#include "mrlc/disturbance.h"
#include "mrlc/kernels/plant_kernel.h"
#include "mrlc/kernels/servo_kernel.h"
#include "mrlc/learning.h"
#include "mrlc/measurement.h"
#include "mrlc/plant.h"
#include "mrlc/reference_model.h"
#include "mrlc/reference_trajectory.h"
#include "mrlc/servo.h"
#include "mrlc/types.h"

namespace mrlc {

/// Every signal of one trial; buffers are sized once (N + 1 samples of state, N of input).
struct TrialRecord {
  int trial = 0;
  double surface_height = 0.0;     ///< x_s of this trial [m]
  std::vector<Vec6> desired;       ///< x_d(j), j = 0..N
  std::vector<Vec6> true_state;    ///< x_k(j), j = 0..N
  std::vector<Vec6> measured;      ///< x_hat_k(j), j = 0..N
  std::vector<Vec3> force_true;    ///< f_k(j), j = 0..N [N]
  std::vector<Vec3> force_measured;///< f_hat_k(j), j = 0..N [N]
  std::vector<Vec3> command;       ///< u_k(j), j = 0..N-1 [u]
  std::vector<Vec3> feedforward;   ///< m_k(j), j = 0..N-1 [u]
  std::vector<Vec6> impedance_error;  ///< w_hat_k(j) of (48), j = 0..N-1

  void resize(int steps);
  int steps() const { return static_cast<int>(command.size()); }
};

/// The per-trial figures of the live table and summary.csv.
struct TrialSummary {
  int trial = 0;
  Vec3 w_inf = Vec3::Zero();  ///< sup_j |w_hat_2(j)| per joint, (52), from measurements [m/s, rad/s, rad/s]
  Vec3 w_true_inf = Vec3::Zero();  ///< the same from the true state and force: the w_k that (17) bounds
  Vec3 e_inf = Vec3::Zero();  ///< sup_j |theta_d(j) - theta_hat(j)| per joint [m, rad, rad]
  double f_max = 0.0;         ///< max true contact force f1 [N]
  int contact_first_step = -1;  ///< first step with f1 > 0, -1 if none
  int contact_last_step = -1;   ///< last step with f1 > 0, -1 if none
  double p_bar = 0.0;         ///< left side of (16) along the measured states of the trial
};

class Experiment {
 public:
  explicit Experiment(const Config& config);

  /// Runs trial k under feedforward m_k and fills the record, including w_hat (48).
  void run_trial(int trial, const FeedforwardProfile& feedforward, TrialRecord& record);
  /// w_hat_k(j) of (48) from the measured signals of a record.
  void compute_impedance_error(TrialRecord& record) const;
  TrialSummary summarise(const TrialRecord& record) const;
  /// m_{k+1} from m_k and the trial's measured signals, by the configured law: (11) on the impedance error
  /// (MRLC), on the tracking error x_d(j+1) - x_hat(j+1) (the trajectory-ILC baseline), or no learning.
  void learn(const TrialRecord& record, const FeedforwardProfile& current, FeedforwardProfile& next) const;

  /// x^0: the reference's initial state theta_d(0), at rest.
  Vec6 nominal_initial_state() const { return desired().front(); }
  const Config& config() const { return config_; }
  const Plant& plant() const { return plant_.plant(); }
  const ServoLaw& servo() const { return servo_.law(); }
  const ReferenceModel& reference_model() const { return reference_model_; }
  const LearningLaw& learning_law() const { return learning_; }
  const std::vector<Vec6>& desired() const { return servo_.desired(); }  ///< x_d(j), the servo's reference
  int steps() const { return config_.task.steps; }

 private:
  Config config_;
  ReferenceModel reference_model_;
  PlantKernel plant_;
  ForceNoise force_noise_;
  ServoKernel servo_;
  LearningLaw learning_;
};

/// A copy of the configuration with every disturbance and noise removed (the nominal, repeatable plant).
Config nominal(const Config& config);

}  // namespace mrlc
