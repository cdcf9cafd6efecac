// Servo law (44): u_k(j) = K_p (theta_d(j) - theta_hat(j)) + K_v (theta_dot_d(j) - theta_dot_hat(j)) + m_k(j).
// (The paper prints K_p twice; the second is K_v.) One law throughout the trial: no switching between free
// motion and contact (Remark 3).
#pragma once

#include "mrlc/config.h"
#include "mrlc/types.h"

namespace mrlc {

class ServoLaw {
 public:
  explicit ServoLaw(const ServoConfig& config) : kp_(config.kp), kv_(config.kv) {}

  /// Command for step j from the desired state x_d(j), the measured state x_hat(j) and the feedforward m_k(j).
  Vec3 command(const Vec6& desired, const Vec6& measured, const Vec3& feedforward) const {
    return kp_.cwiseProduct(position(desired) - position(measured)) +
           kv_.cwiseProduct(velocity(desired) - velocity(measured)) + feedforward;
  }
  const Vec3& kp() const { return kp_; }
  const Vec3& kv() const { return kv_; }

 private:
  Vec3 kp_, kv_;
};

}  // namespace mrlc
