// Rigid-body dynamics of the 3-DOF SCARA arm (38)-(40), with the parts of a real arm the paper omits.
//
// Joint order theta = [z1, theta2, theta3]: z1 is the prismatic vertical axis that carries all three links
// (positive up, metres), theta2 and theta3 are the revolute shoulder and elbow (radians). The links are
// point masses at the link ends, as (40) implies. Equation of motion, with f the contact force ON the robot
// in joint space (positive pushes it out of the surface, i.e. up for z1):
//
//   M(theta) theta_ddot + V(theta, theta_dot) + B theta_dot = tau(u) + f + tau_limit(theta, theta_dot)
//
//   M      (40) plus the reflected rotor inertia on the diagonal          [kg, kg m^2]
//   V      (40): v1 = (m1 + m2 + m3) g - counterbalance, v2, v3 Coriolis [N, N m]
//   B      viscous friction, diagonal                                    [N s/m, N m s/rad]
//   tau(u) = clamp(K_drive u, -effort_limit, effort_limit)               [N, N m]
//   tau_limit  one-sided spring-damper end stops that push only          [N, N m]
//
// The paper's (38) writes -M^-1 f, which contradicts (45)/(46); here f acts on the robot and enters with +.
// With this convention (45) at rest in contact reads f = K_m (z - z_d), which is K_m (z_s - z_d) > 0 on a
// stiff surface z ~ z_s when the commanded point z_d lies below it: the surface pushes, never pulls.
#pragma once

#include "mrlc/config.h"
#include "mrlc/types.h"

namespace mrlc {

class ScaraModel {
 public:
  explicit ScaraModel(const PlantConfig& config);

  /// M(theta) of (40) plus rotor inertia: symmetric positive definite [kg, kg m^2].
  Mat3 mass_matrix(const Vec3& theta) const;
  /// V(theta, theta_dot) of (40), gravity net of the counterbalance [N, N m].
  Vec3 bias(const Vec3& theta, const Vec3& theta_dot) const;
  /// Drive effort for a command u, saturated at the effort limits [N, N m].
  Vec3 effort(const Vec3& command) const;
  /// End-stop effort: zero inside the joint limits, a pushing spring-damper beyond them [N, N m].
  Vec3 joint_limit_effort(const Vec3& theta, const Vec3& theta_dot) const;
  /// theta_ddot for a given drive effort and external (contact) force f on the robot.
  Vec3 acceleration(const Vec3& theta, const Vec3& theta_dot, const Vec3& effort, const Vec3& f) const;

  /// 1/2 theta_dot' M theta_dot [J].
  double kinetic_energy(const Vec3& theta, const Vec3& theta_dot) const;
  /// Gravity (net of the counterbalance) and end-stop spring energy [J], zero at z1 = 0.
  double potential_energy(const Vec3& theta) const;

  const PlantConfig& config() const { return config_; }

 private:
  PlantConfig config_;
};

}  // namespace mrlc
