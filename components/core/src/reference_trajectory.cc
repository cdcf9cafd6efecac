#include "mrlc/reference_trajectory.h"

namespace mrlc {

namespace {

struct Blend {
  double value, rate, curvature;  // b, db/dt, d2b/dt2
};

/// Quintic blend b(s) = 6s^5 - 15s^4 + 10s^3 at s = t / T, clamped to [0, 1], with time derivatives.
Blend quintic(double t, double T) {
  if (t <= 0.0) return {0.0, 0.0, 0.0};
  if (t >= T) return {1.0, 0.0, 0.0};
  const double s = t / T;
  const double s2 = s * s, s3 = s2 * s;
  return {s3 * (10.0 + s * (-15.0 + 6.0 * s)), 30.0 * s2 * (1.0 - s) * (1.0 - s) / T,
          60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (T * T)};
}

}  // namespace

ReferenceTrajectory::ReferenceTrajectory(const TaskConfig& task)
    : z0_(task.z1_start_m),
      depth_(task.z1_depth_m),
      t1_(task.z1_segment_samples / task.sample_rate_Hz),
      start_(task.theta_start),
      travel_(task.theta_travel),
      t2_(task.theta_segment_samples / task.sample_rate_Hz),
      dt_(task.control_period_s()) {}

TrajectoryPoint ReferenceTrajectory::at(double t) const {
  TrajectoryPoint p;
  // z1d: down by depth over T1, back up over the next T1.
  const Blend down = quintic(t, t1_);
  const Blend up = quintic(t - t1_, t1_);
  p.position[0] = z0_ - depth_ * down.value + depth_ * up.value;
  p.velocity[0] = -depth_ * down.rate + depth_ * up.rate;
  p.acceleration[0] = -depth_ * down.curvature + depth_ * up.curvature;
  // theta2d, theta3d: one blend over T2.
  const Blend turn = quintic(t, t2_);
  for (int i = 1; i < kJoints; ++i) {
    p.position[i] = start_[i] + travel_[i] * turn.value;
    p.velocity[i] = travel_[i] * turn.rate;
    p.acceleration[i] = travel_[i] * turn.curvature;
  }
  return p;
}

}  // namespace mrlc
