// Fixed-size Eigen types in the paper's notation.
//
// Joint vector theta = [z1, theta2, theta3]: z1 is the prismatic vertical axis in metres (positive up),
// theta2 and theta3 are revolute joints in radians. State x = [theta; theta_dot] in R^6 as in (41).
#pragma once

#include <Eigen/Core>

namespace mrlc {

inline constexpr int kJoints = 3;
inline constexpr int kState = 2 * kJoints;

using Vec3 = Eigen::Matrix<double, kJoints, 1>;
using Vec6 = Eigen::Matrix<double, kState, 1>;
using Mat3 = Eigen::Matrix<double, kJoints, kJoints>;
using Mat6 = Eigen::Matrix<double, kState, kState>;
using Mat63 = Eigen::Matrix<double, kState, kJoints>;
using Mat36 = Eigen::Matrix<double, kJoints, kState>;

/// Position part of a state x = [theta; theta_dot].
inline auto position(const Vec6& x) { return x.head<kJoints>(); }
/// Velocity part of a state x = [theta; theta_dot].
inline auto velocity(const Vec6& x) { return x.tail<kJoints>(); }

inline Vec6 stack(const Vec3& theta, const Vec3& theta_dot) {
  Vec6 x;
  x << theta, theta_dot;
  return x;
}

}  // namespace mrlc
