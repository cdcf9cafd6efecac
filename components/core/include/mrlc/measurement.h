// Measurement models (A6)/(8): encoders with a differentiator for joint state, a noisy force sensor.
//
// Encoders: joint 1 counts 0.01044 mm a pulse at the joint. Joints 2 and 3 have 600 and 800 lines per
// revolution on the motor, decoded in quadrature (x4) before a gear of ratio n, so a count is
// 2 pi / (lines * 4 * n) rad at the joint (at the joint itself 600 lines would be 10.5 mrad a pulse, and a
// differentiator at Delta = 20.5 ms would turn one pulse into 0.5 rad/s). Positions are quantised to the
// nearest count. Velocity is either the true one (ideal sensors) or, as in the paper, the backward
// difference of measured positions, (theta_hat(j) - theta_hat(j-1)) / Delta, 0 at the first step of a trial.
//
// Force: the sensor measures f in joint space; each noise stage of the chain applies, in order, to every
// component (so f2, f3, zero in truth, carry noise too). Every stage draws from its own seeded stream.
#pragma once

#include <vector>

#include "mrlc/config.h"
#include "mrlc/random.h"
#include "mrlc/types.h"

namespace mrlc {

struct JointMeasurement {
  Vec3 position;  ///< theta_hat [m, rad, rad]
  Vec3 velocity;  ///< theta_dot_hat [m/s, rad/s, rad/s]
  Vec6 state() const { return stack(position, velocity); }
};

class JointSensor {
 public:
  JointSensor(const MeasurementConfig& config, double dt);

  /// Forgets the differentiator's history (start of a trial).
  void reset() { first_ = true; }
  /// Measures the true state x(j). Called once per control step, in order.
  JointMeasurement measure(const Vec6& x);
  /// Position resolution of each joint, 0 when quantisation is off [m, rad, rad].
  const Vec3& resolution() const { return resolution_; }

 private:
  Vec3 quantise(const Vec3& theta) const;

  MeasurementConfig config_;
  double dt_;
  Vec3 resolution_ = Vec3::Zero();
  Vec3 previous_ = Vec3::Zero();
  bool first_ = true;
};

class ForceNoise {
 public:
  ForceNoise(std::vector<ForceNoiseStage> stages, double dt);

  /// Re-derives every stage's random stream for trial k and restarts the bias of drift stages.
  void reset(std::uint64_t seed, int trial);
  /// Measured force f_hat(j) = f(j) + n_2(j) for the true force of step j.
  Vec3 apply(const Vec3& force);
  bool empty() const { return stages_.empty(); }

 private:
  std::vector<ForceNoiseStage> stages_;
  std::vector<Random> streams_;
  std::vector<Vec3> bias_;
  double dt_;
};

}  // namespace mrlc
