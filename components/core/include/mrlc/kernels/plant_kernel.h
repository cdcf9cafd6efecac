// The plant role's kernel: the simulated SCARA arm (38)-(40) with its surface, its encoders (A6) and the
// trial-to-trial fluctuation (A5), one control period per step. No DDS, no threads, no clock: the in-process
// runner (Experiment::run_trial) and the DDS plant (components/plant) drive the same object, so both run the
// same reset sequence and the same step code.
//
//   inputs   start(k, N)            TrialControl START(k) from the learner: checked, then the reset of trial k
//            command(k, j, u, m)    ServoCommand u_k(j) and the m_k(j) it carries: checked, then held as the
//                                   command the next period runs under
//            advance()              one period under the held command (lockstep: at once; realtime: at the
//                                   tick, the last command again when the step's own came late)
//   outputs  PlantOutput            x_hat_k(j) (joint_state), x_k(j) and f_k(j) (plant_state, plant_trace)
//
// The lockstep protocol is the kernel's, so the in-process run goes through the same checks as the DDS
// plant: a START beyond the configured trials, of another length, during a trial or not after the last one
// is refused; a command for any other trial or step than the one the plant waits for is refused. A refusal
// changes nothing. start_trial() and step() are the reset and the period without the protocol (tests,
// benchmarks and the convergence analysis re-run trials).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "mrlc/config.h"
#include "mrlc/disturbance.h"
#include "mrlc/measurement.h"
#include "mrlc/physics_engine.h"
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

/// Why the plant refuses a START or a command (counted by the DDS plant under to_string's text).
enum class PlantRefusal {
  kNone,
  kStartBeyondTrials,  ///< START(k), k >= experiment.trials
  kStartOtherLength,   ///< START with another number of steps than task.steps
  kStartDuringTrial,   ///< START while a trial is in progress
  kStartNotAfterLast,  ///< START(k), k <= the last trial started
  kCommandOutOfOrder,  ///< a command for another trial or step than the one awaited, or between trials
};
/// "START of a trial beyond the configured trials", ...: for logs and metadata.yaml.
const char* to_string(PlantRefusal refusal);

class PlantKernel {
 public:
  /// The configuration the kernel needs, and no more (the engine has the plant and surface sections).
  struct Parameters {
    int trials = 0;                    ///< experiment.trials: a START beyond them is refused
    int steps = 0;                     ///< task.steps, N
    double dt = 0;                     ///< task.control_period_s(), Delta
    Vec6 x0 = Vec6::Zero();            ///< x^0: theta_d(0) at rest
    TrialConditionsConfig conditions;  ///< sigma_k (7) and x_s of trial k
    MeasurementConfig measurement;     ///< the encoders (A6)
    static Parameters of(const Config& config);
  };

  /// Over our own engine (plant.h). Throws std::invalid_argument when the configuration names another
  /// engine: that one comes from make_physics_engine (components/plant/physics_engines.h).
  explicit PlantKernel(const Config& config);
  /// Over the given engine, which simulates config.plant and config.surface.
  PlantKernel(const Config& config, std::unique_ptr<PhysicsEngine> engine);
  /// A copy runs on from the same state, over a clone of the engine.
  PlantKernel(const PlantKernel& other);
  PlantKernel& operator=(const PlantKernel&) = delete;

  // ---- The lockstep protocol.
  /// START(k) of a trial of `num_steps` steps: the reset of trial k (start_trial), or the refusal.
  PlantRefusal start(std::uint32_t trial, std::uint32_t num_steps);
  /// The command stamped (trial, step) with its feedforward m: held for the next period when it is the
  /// command of the step the plant waits for (awaits_command), else refused.
  PlantRefusal command(std::uint32_t trial, std::uint32_t step, const Vec3& u, const Vec3& m);
  /// One period under the held command (the last one accepted; zero before the first of a trial); returns
  /// step j + 1. Throws std::logic_error between trials.
  const PlantOutput& advance() { return step(held_command_); }
  /// A trial runs and its step j < N waits for its command.
  bool awaits_command() const { return !between_trials(); }
  const Vec3& held_command() const { return held_command_; }
  const Vec3& held_feedforward() const { return held_feedforward_; }  ///< the m(j) that came with it

  /// The reset sequence of trial k: the arm to x^0 + sigma_k (7) on the surface of trial k (A4), the encoders
  /// and the fluctuation stream (A5) restarted; returns step 0.
  const PlantOutput& start_trial(int k);
  /// One period Delta under command u(j) (and the fluctuation of this step); returns step j + 1. Throws
  /// std::logic_error outside a trial (no start_trial, or step N reached).
  const PlantOutput& step(const Vec3& command);
  /// Why the state is not finite (the integration diverged), or nullptr: the DDS plant stops on it before
  /// publishing; the in-process runner records it and the analysis reports it (analysis.h).
  const char* non_finite() const;
  /// What the engine reported of the last step (MuJoCo's warnings), or "": the DDS plant stops on it before
  /// publishing, as on a non-finite state.
  std::string engine_fault() const { return engine_->fault(); }

  const PlantOutput& output() const { return output_; }
  /// Between trials: no start_trial yet, or step N reached.
  bool between_trials() const { return output_.trial < 0 || output_.step >= parameters_.steps; }
  int steps() const { return parameters_.steps; }
  double surface_height() const { return surface_height_; }
  double dt() const { return parameters_.dt; }
  const PhysicsEngine& engine() const { return *engine_; }

 private:
  void show();

  const Parameters parameters_;
  std::unique_ptr<PhysicsEngine> engine_;
  JointSensor encoders_;
  Fluctuation fluctuation_;
  double surface_height_ = 0.0;
  PlantOutput output_;
  int last_started_ = -1;
  Vec3 held_command_ = Vec3::Zero();
  Vec3 held_feedforward_ = Vec3::Zero();
};

}  // namespace mrlc
