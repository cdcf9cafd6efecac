// The noise of mrlc_force_replay --trace FILE: f_hat = f + a recorded noise trace (plain C++, no DDS).
//
// FILE is CSV with the header n1,n2,n3 and one row of noise [N] per sample. Sample j of trial k adds row
// (k (N + 1) + j) mod rows, so a trace of one trial's N + 1 rows repeats every trial.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "mrlc/types.h"

namespace mrlc::force_replay {

/// The NoiseModel of mrlc_force_replay --trace (ForceSensorNode).
class ReplayedNoise {
 public:
  /// Reads `path`; throws std::runtime_error naming the file (and line) when it is not such a trace.
  ReplayedNoise(const std::string& path, int steps);

  void start_trial(int /*k*/) {}
  Vec3 measure(const Vec3& f, int k, int j) const;

 private:
  std::size_t samples_per_trial_;
  std::vector<Vec3> trace_;
};

}  // namespace mrlc::force_replay
