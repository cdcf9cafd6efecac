// One MRLC experiment in a single process: the plant, its sensors, the servo and the learner of one robot,
// trial after trial, with no middleware. The plant, the servo and the learner are the role kernels the DDS
// processes run (kernels/plant_kernel.h, force_sensor_kernel.h, servo_kernel.h, learner_kernel.h): the
// in-process and the distributed run execute the same step code in the same order, which is what makes
// their results equal bit for bit.
#pragma once

#include <memory>
#include <stdexcept>
#include <vector>

#include "mrlc/config.h"
#include "mrlc/disturbance.h"
#include "mrlc/kernels/force_sensor_kernel.h"
#include "mrlc/kernels/learner_kernel.h"
#include "mrlc/kernels/plant_kernel.h"
#include "mrlc/kernels/servo_kernel.h"
#include "mrlc/learning.h"
#include "mrlc/measurement.h"
#include "mrlc/plant.h"
#include "mrlc/reference_model.h"
#include "mrlc/reference_trajectory.h"
#include "mrlc/servo.h"
#include "mrlc/trial_record.h"
#include "mrlc/types.h"

namespace mrlc {

/// The engine stopped a trial (its warning, e.g. an unstable step): what it said, with the trial and step.
struct EngineFault : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Experiment {
 public:
  /// Over the analytic engine (plant.engine: analytic; else std::invalid_argument, see PlantKernel).
  explicit Experiment(const Config& config);
  /// Over the given engine (make_physics_engine, components/plant/physics_engines.h).
  Experiment(const Config& config, std::unique_ptr<PhysicsEngine> engine);

  /// Runs trial k under feedforward m_k and fills the record, including w_hat (48). Throws EngineFault when
  /// the engine reports a fault (MuJoCo's warnings): the trial is not recorded.
  void run_trial(int trial, const FeedforwardProfile& feedforward, TrialRecord& record);
  /// The learner's computations between trials (LearnerKernel): w_hat (48), the summary, m_{k+1}.
  void compute_impedance_error(TrialRecord& record) const { learner_.compute_impedance_error(record); }
  TrialSummary summarise(const TrialRecord& record) const { return learner_.summarise(record); }
  void learn(const TrialRecord& record, const FeedforwardProfile& current, FeedforwardProfile& next) const {
    learner_.learn(record, current, next);
  }
  /// The learner of the run, with its trial sequence (mrlc_inprocess drives it like the DDS learner).
  LearnerKernel& learner() { return learner_; }

  /// x^0: the reference's initial state theta_d(0), at rest.
  Vec6 nominal_initial_state() const { return desired().front(); }
  const Config& config() const { return config_; }
  /// The analytic plant (38)-(40): the model the convergence analysis linearises, whatever the engine.
  const Plant& plant() const { return model_; }
  const PhysicsEngine& engine() const { return plant_.engine(); }
  const ServoLaw& servo() const { return servo_.law(); }
  const ReferenceModel& reference_model() const { return learner_.reference_model(); }
  const LearningLaw& learning_law() const { return learner_.learning_law(); }
  const std::vector<Vec6>& desired() const { return servo_.desired(); }  ///< x_d(j), the servo's reference
  int steps() const { return config_.task.steps; }

 private:
  Config config_;
  Plant model_;
  PlantKernel plant_;
  ForceSensorKernel<ConfiguredForceNoise> force_sensor_;
  ServoKernel servo_;
  LearnerKernel learner_;
};

/// A copy of the configuration with every disturbance and noise removed (the nominal, repeatable plant).
Config nominal(const Config& config);

}  // namespace mrlc
