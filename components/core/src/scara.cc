#include "mrlc/scara.h"

#include <cmath>

namespace mrlc {

ScaraModel::ScaraModel(const PlantConfig& config) : config_(config) {}

Mat3 ScaraModel::mass_matrix(const Vec3& theta) const {
  const double m1 = config_.link_mass_kg[0], m2 = config_.link_mass_kg[1], m3 = config_.link_mass_kg[2];
  const double a2 = config_.link2_length_m, a3 = config_.link3_length_m;
  const double c3 = std::cos(theta[2]);
  Mat3 M = Mat3::Zero();  // (40): m12 = m13 = 0
  M(0, 0) = m1 + m2 + m3;
  M(1, 1) = (m2 + m3) * a2 * a2 + m3 * a3 * a3 + 2.0 * m3 * a2 * a3 * c3;
  M(1, 2) = M(2, 1) = m3 * a3 * a3 + m3 * a2 * a3 * c3;
  M(2, 2) = m3 * a3 * a3;
  M.diagonal() += config_.rotor_inertia;
  return M;
}

Vec3 ScaraModel::bias(const Vec3& theta, const Vec3& theta_dot) const {
  const double m3 = config_.link_mass_kg[2];
  const double h = m3 * config_.link2_length_m * config_.link3_length_m * std::sin(theta[2]);
  const double weight = config_.link_mass_kg.sum() * config_.gravity_mps2;
  return Vec3(weight - config_.counterbalance_N, -h * (theta_dot[2] * theta_dot[2] + 2.0 * theta_dot[1] * theta_dot[2]),
              h * theta_dot[1] * theta_dot[1]);
}

Vec3 ScaraModel::effort(const Vec3& command) const {
  return config_.drive_gain.cwiseProduct(command).cwiseMax(-config_.effort_limit).cwiseMin(config_.effort_limit);
}

Vec3 ScaraModel::joint_limit_effort(const Vec3& theta, const Vec3& theta_dot) const {
  Vec3 tau = Vec3::Zero();
  for (int i = 0; i < kJoints; ++i) {
    if (theta[i] < config_.joint_lower[i]) {
      const double push =
          config_.limit_stiffness[i] * (config_.joint_lower[i] - theta[i]) - config_.limit_damping[i] * theta_dot[i];
      tau[i] = std::max(0.0, push);
    } else if (theta[i] > config_.joint_upper[i]) {
      const double push =
          config_.limit_stiffness[i] * (theta[i] - config_.joint_upper[i]) + config_.limit_damping[i] * theta_dot[i];
      tau[i] = -std::max(0.0, push);
    }
  }
  return tau;
}

Vec3 ScaraModel::acceleration(const Vec3& theta, const Vec3& theta_dot, const Vec3& effort, const Vec3& f) const {
  const Mat3 M = mass_matrix(theta);
  const Vec3 rhs = effort + f + joint_limit_effort(theta, theta_dot) - bias(theta, theta_dot) -
                   config_.viscous_friction.cwiseProduct(theta_dot);
  // z1 is decoupled (m12 = m13 = 0); the 2x2 shoulder-elbow block is solved in closed form.
  const double det = M(1, 1) * M(2, 2) - M(1, 2) * M(2, 1);
  return Vec3(rhs[0] / M(0, 0), (M(2, 2) * rhs[1] - M(1, 2) * rhs[2]) / det,
              (M(1, 1) * rhs[2] - M(2, 1) * rhs[1]) / det);
}

double ScaraModel::kinetic_energy(const Vec3& theta, const Vec3& theta_dot) const {
  return 0.5 * theta_dot.dot(mass_matrix(theta) * theta_dot);
}

double ScaraModel::potential_energy(const Vec3& theta) const {
  double energy = (config_.link_mass_kg.sum() * config_.gravity_mps2 - config_.counterbalance_N) * theta[0];
  for (int i = 0; i < kJoints; ++i) {
    const double beyond = theta[i] < config_.joint_lower[i]   ? config_.joint_lower[i] - theta[i]
                          : theta[i] > config_.joint_upper[i] ? theta[i] - config_.joint_upper[i]
                                                              : 0.0;
    energy += 0.5 * config_.limit_stiffness[i] * beyond * beyond;
  }
  return energy;
}

}  // namespace mrlc
