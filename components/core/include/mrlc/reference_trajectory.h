// Reference trajectory theta_d(t) of (53), with analytic velocity and acceleration.
//
// (53) as printed has typos; each blend is the quintic b(s) = 6s^5 - 15s^4 + 10s^3, s = t / T_seg, which
// goes from 0 to 1 with zero velocity and acceleration at both ends:
//   z1d(t)     = z0 - D b(t / T1)            0 <= t < T1,
//              = z0 - D + D b((t - T1) / T1)  T1 <= t < 2 T1,   then z0,
//   theta2d(t) = theta2_0 + d2 b(t / T2)     0 <= t < T2,       then theta2_0 + d2,
//   theta3d(t) = theta3_0 + d3 b(t / T2)     (d3 < 0).
// with T1 = 1500 / f_s and T2 = 3000 / f_s in the paper.
#pragma once

#include "mrlc/config.h"
#include "mrlc/types.h"

namespace mrlc {

struct TrajectoryPoint {
  Vec3 position;      ///< theta_d [m, rad, rad]
  Vec3 velocity;      ///< theta_dot_d [m/s, rad/s, rad/s]
  Vec3 acceleration;  ///< theta_ddot_d [m/s^2, rad/s^2, rad/s^2]
  Vec6 state() const { return stack(position, velocity); }
};

class ReferenceTrajectory {
 public:
  explicit ReferenceTrajectory(const TaskConfig& task);

  /// theta_d and its derivatives at time t [s] from the trial start.
  TrajectoryPoint at(double t) const;
  /// At control step j (t = j Delta).
  TrajectoryPoint at_step(int j) const { return at(j * dt_); }

 private:
  double z0_, depth_, t1_;
  Vec3 start_, travel_;
  double t2_;
  double dt_;
};

}  // namespace mrlc
