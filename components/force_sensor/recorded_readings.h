// The measured forces of a recorded run, played back as a force sensor's readings (mrlc_force_replay
// --recording RUN.mcap): reading (trial k, step j) of the new run is the recorded f_hat_k(j), whatever the
// new true force. Plain C++ over the project's MCAP reader and the generated type support (no participant):
//
//   RecordedRun::load(path, needs)   reads mrlc/robot<R>/force_trace (and plant_trace, for the true forces)
//                                    of a logger's run.mcap or an `mrlc_topic record` file, checks every
//                                    message (it is input from disk) and that the run's trials are all there
//   RecordedReadings                 the NoiseModel given to ForceSensorNode: measure() looks (k, j) up, and
//                                    counts the steps whose true force is not the recording's
//
// A refused recording throws RecordingError naming the file and what is wrong or missing, e.g.
// "run.mcap holds trials 0-4 of 721 steps; this run needs 20 trials of 721 steps (N = 720)".
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "mrlc/types.h"

namespace mrlc::force_replay {

class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What the new run needs from the recording: robot R's topics, trials 0 .. trials - 1 of N = steps.
struct Needs {
  std::uint32_t robot_id = 0;
  int trials = 0;
  int steps = 0;
};

class RecordedRun {
 public:
  /// Reads and checks `path`; throws RecordingError (or, if the file cannot be read at all, the reader's
  /// std::runtime_error naming it).
  static RecordedRun load(const std::string& path, const Needs& needs);

  /// The recorded measured force of (k, j), k < trials(), j <= steps().
  const Vec3& measured(int k, int j) const { return measured_[index(k, j)]; }
  /// The recorded true force of (k, j), or nullptr where the file holds none (no plant_trace channel, or
  /// its chunk was not recorded).
  const Vec3* true_force(int k, int j) const;

  int trials() const { return needs_.trials; }
  int steps() const { return needs_.steps; }
  const std::string& path() const { return path_; }
  /// The file's plant_trace channel was there (the true forces are compared).
  bool has_plant_trace() const { return has_plant_trace_; }
  /// One line on what the file holds beyond the run's needs, or why the true forces are not compared.
  const std::string& note() const { return note_; }

 private:
  std::size_t index(int k, int j) const {
    return static_cast<std::size_t>(k) * static_cast<std::size_t>(needs_.steps + 1) + static_cast<std::size_t>(j);
  }

  std::string path_;
  Needs needs_;
  std::vector<Vec3> measured_;    // trials x (N + 1), row (k, j) at k (N + 1) + j
  std::vector<Vec3> true_force_;  // the same, or empty without plant_trace
  std::vector<std::uint8_t> has_true_force_;
  bool has_plant_trace_ = false;
  std::string note_;
};

/// How the new run's true forces compare with the recording's, over the steps measured so far.
struct Comparison {
  std::uint64_t steps = 0;                ///< distinct (k, j) measured
  std::uint64_t differing = 0;            ///< of those, with a true force other than the recorded one
  std::uint64_t not_compared = 0;         ///< of those, with no recorded true force
  int first_trial = -1, first_step = -1;  ///< the first differing step (in trial, then step order)
  double largest_difference = 0.0;        ///< max over the differing steps of |f_true - recorded f_true|_inf [N]
  std::uint64_t outside = 0;              ///< measure() calls outside the trials loaded (given NaN)
};

/// The NoiseModel of mrlc_force_replay --recording: f_hat_k(j) = the recorded f_hat_k(j).
///
/// Copies share the recording and the comparison (ForceSensorNode copies its model for each attempt; the
/// comparison is kept per (k, j), so a trial measured again counts once). Not thread-safe: ForceSensorNode
/// calls measure() under its mutex; read comparison() once it is done.
class RecordedReadings {
 public:
  explicit RecordedReadings(std::shared_ptr<const RecordedRun> run);

  void start_trial(int /*k*/) {}
  /// The recorded measured force of (k, j). Outside the recording (never, once load() accepted it for the
  /// run): NaN, which every reader refuses, and an error logged.
  Vec3 measure(const Vec3& f_true, int k, int j);

  Comparison comparison() const;
  /// The line the sensor logs at the end of the run: whether the readings belong to this motion.
  std::string summary() const;

 private:
  std::shared_ptr<const RecordedRun> run_;
  // Per (k, j): 0 not measured, 1 the recorded true force, 2 another, 3 none recorded.
  std::shared_ptr<std::vector<std::uint8_t>> seen_;
  std::shared_ptr<std::vector<double>> difference_;  // |f_true - recorded|_inf where 2
  std::shared_ptr<std::uint64_t> outside_;           // measure() calls outside the recording
};

}  // namespace mrlc::force_replay
