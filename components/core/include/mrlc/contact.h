// Contact with a horizontal surface under the end effector, at height x_s in z1 (unknown to the controller).
//
// Penetration d = x_s - z1 (positive when the end effector is below the surface). The surface pushes only:
//   f1 = max(0, k d^e + lambda d^e d_dot)  for d > 0,   f1 = 0 otherwise,      f = [f1, 0, 0]   [N]
// k d^e is Hertz-like for e = 1.5; the Hunt-Crossley damping term lambda d^e d_dot vanishes at first touch
// (no force jump) and is clamped so the surface never pulls. A frictionless steel ball (section 4) makes
// f2 = f3 = 0. Its stored energy is k d^(e+1) / (e + 1).
#pragma once

#include "mrlc/config.h"
#include "mrlc/types.h"

namespace mrlc {

class ContactSurface {
 public:
  explicit ContactSurface(const SurfaceConfig& config) : config_(config) {}

  /// Contact force on the robot in joint space for a surface at height [m].
  Vec3 force(const Vec3& theta, const Vec3& theta_dot, double height) const;
  /// Elastic energy stored in the surface [J].
  double potential_energy(const Vec3& theta, double height) const;
  bool enabled() const { return config_.enabled; }

 private:
  SurfaceConfig config_;
};

}  // namespace mrlc
