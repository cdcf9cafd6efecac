#include "mrlc/contact.h"

#include <algorithm>
#include <cmath>

namespace mrlc {

Vec3 ContactSurface::force(const Vec3& theta, const Vec3& theta_dot, double height) const {
  const double d = height - theta[0];
  if (!config_.enabled || d <= 0.0) return Vec3::Zero();
  const double d_pow = std::pow(d, config_.exponent);
  const double d_dot = -theta_dot[0];
  return Vec3(std::max(0.0, config_.stiffness * d_pow + config_.damping * d_pow * d_dot), 0.0, 0.0);
}

double ContactSurface::potential_energy(const Vec3& theta, double height) const {
  const double d = height - theta[0];
  if (!config_.enabled || d <= 0.0) return 0.0;
  return config_.stiffness * std::pow(d, config_.exponent + 1.0) / (config_.exponent + 1.0);
}

}  // namespace mrlc
