// The plant's physics engine: what PlantKernel needs of a simulator, and no more. The kernel keeps the
// lockstep protocol, the reset sequence of a trial, the encoders (A6) and the fluctuation (A5); an engine
// only integrates the arm and its surface over one control period and says what the contact force is.
//
// Two engines implement it: Plant (plant.h), our own RK4 over (38)-(40) with the Hertz-like surface, and
// the MuJoCo engine (components/mujoco). plant.engine in the configuration selects one.
#pragma once

#include <memory>
#include <string>

#include "mrlc/types.h"

namespace mrlc {

class PhysicsEngine {
 public:
  virtual ~PhysicsEngine() = default;

  /// Starts a trial: state x^0 + sigma_k (7) at rest or not, surface at the given height [m] (A4).
  virtual void reset(const Vec6& x0, double surface_height) = 0;
  /// Advances one control period Delta with u(j) + d_k(j) held over it (zero-order hold, as a DAC does).
  virtual void step(const Vec3& command, const Vec3& fluctuation) = 0;
  /// x = [theta, theta_dot] at the end of the last period [m, rad, m/s, rad/s].
  virtual const Vec6& state() const = 0;
  /// The contact force on the robot in joint space at the current state [N, N m, N m] (f of (38)).
  virtual Vec3 contact_force() const = 0;
  /// Why the engine cannot go on (MuJoCo's warning of an unstable or bad step), or "" when it can.
  virtual std::string fault() const { return {}; }
  /// "analytic" or "mujoco": for logs and metadata.
  virtual const char* name() const = 0;
  /// A copy in the same state (a PlantKernel copy runs on from where the original is).
  virtual std::unique_ptr<PhysicsEngine> clone() const = 0;
};

}  // namespace mrlc
