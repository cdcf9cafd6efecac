// The force-sensor role's kernel: the true contact force f_k(j) of each step through a noise model into the
// measured f_hat_k(j) (A6), the steps of a trial in order, since the noise streams are drawn in step order.
// No DDS, no threads, no clock: Experiment::run_trial (a step at a time) and the DDS force sensors
// (components/force_sensor: a trace chunk at a time, the configured chain or a replayed trace) call it.
//
//   inputs   measure(k, j, f_true[0..n))   the true forces of steps j .. j + n - 1 of trial k (plant_trace);
//                                          steps from 0 start trial k: the noise streams restart
//   outputs  f_hat[0..n)                    the measured forces of the same steps (force, force_trace), or why
//                                          the steps were refused (ForceSensorRefusal: not the next ones of the
//                                          trial, a repeat)
//            integrity_error()             two writers of plant_trace disagree: steps already measured come
//                                          again with other forces, or a trial begins while another is under
//                                          way (a run never does either); the caller stops, nothing more is
//                                          measured
//
// A NoiseModel has  void start_trial(int k);  Vec3 measure(const Vec3& f_true, int k, int j);
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mrlc/config.h"
#include "mrlc/measurement.h"
#include "mrlc/types.h"

namespace mrlc {

/// The noise chain of the configuration (force_noise:), its streams seeded by (seed, trial).
class ConfiguredForceNoise {
 public:
  explicit ConfiguredForceNoise(const Config& config)
      : seed_(config.experiment.seed), chain_(config.force_noise, config.task.control_period_s()) {}
  void start_trial(int k) { chain_.reset(seed_, k); }
  Vec3 measure(const Vec3& f, int /*k*/, int /*j*/) { return chain_.apply(f); }

 private:
  std::uint64_t seed_;
  ForceNoise chain_;
};

/// Why the sensor refuses a chunk of steps (counted by the DDS sensor under to_string's text).
enum class ForceSensorRefusal {
  kNone,
  kBeyondTrial,     ///< steps beyond N (or a negative first step or count)
  kRepeat,          ///< steps already measured, with the same true forces
  kOutOfOrder,      ///< not the next steps of the trial, or a trial that does not start at step 0
  kIntegrityError,  ///< integrity_error() is set: two writers of plant_trace disagree
};
/// "steps beyond the trial", ...: for logs and metadata.yaml.
inline const char* to_string(ForceSensorRefusal refusal) {
  switch (refusal) {
    case ForceSensorRefusal::kNone:
      return "accepted";
    case ForceSensorRefusal::kBeyondTrial:
      return "steps beyond the trial";
    case ForceSensorRefusal::kRepeat:
      return "a repeat of steps already measured";
    case ForceSensorRefusal::kOutOfOrder:
      return "plant trace chunk out of order";
    case ForceSensorRefusal::kIntegrityError:
      return "integrity error";
  }
  return "?";
}

template <class NoiseModel>
class ForceSensorKernel {
 public:
  ForceSensorKernel(NoiseModel noise, int steps)
      : noise_(std::move(noise)), steps_(steps), f_true_(static_cast<std::size_t>(steps) + 1) {}

  /// f_hat of steps first .. first + count - 1 of trial k into f_hat[0 .. count). kNone, or why refused;
  /// once two writers disagreed (integrity_error()), kIntegrityError for every chunk.
  ForceSensorRefusal measure(int trial, int first, const Vec3* f_true, int count, Vec3* f_hat) {
    using R = ForceSensorRefusal;
    if (!integrity_error_.empty()) return R::kIntegrityError;
    if (first < 0 || count < 0 || first + count > steps_ + 1) return R::kBeyondTrial;
    if (trial == trial_ && first < next_step_) {  // measured already: the same chunk again, or another writer's
      for (int r = 0; r < count && first + r < next_step_; ++r)
        if (f_true[r] != f_true_[static_cast<std::size_t>(first + r)]) {
          integrity_error_ = "trial " + std::to_string(trial) + ", step " + std::to_string(first + r) +
                             ": a true force other than the one already measured";
          return R::kIntegrityError;
        }
      return R::kRepeat;
    }
    if (first == 0 && trial != trial_) {  // a new trial: its noise streams start
      if (trial_ >= 0 && next_step_ <= steps_) {
        integrity_error_ = "trial " + std::to_string(trial) + " begins while trial " + std::to_string(trial_) +
                           " is at step " + std::to_string(next_step_);
        return R::kIntegrityError;
      }
      trial_ = trial;
      next_step_ = 0;
      noise_.start_trial(trial);
    }
    if (trial != trial_ || first != next_step_) return R::kOutOfOrder;
    for (int r = 0; r < count; ++r) {
      f_true_[static_cast<std::size_t>(first + r)] = f_true[r];
      f_hat[r] = noise_.measure(f_true[r], trial, first + r);
    }
    next_step_ = first + count;
    return R::kNone;
  }

  int trial() const { return trial_; }          ///< -1 before the first
  int next_step() const { return next_step_; }  ///< the step the next chunk of the trial starts at
  /// Empty, or what two writers of plant_trace disagree on ("trial 3, step 128: ...").
  const std::string& integrity_error() const { return integrity_error_; }

 private:
  NoiseModel noise_;
  int steps_;
  int trial_ = -1;
  int next_step_ = 0;
  std::vector<Vec3> f_true_;  // the true forces of the trial's steps measured so far
  std::string integrity_error_;
};

}  // namespace mrlc
