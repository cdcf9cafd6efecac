// The servo role's kernel: the servo law (44), u_k(j) = PD on x_d(j) - x_hat_k(j) plus the learned
// feedforward m_k(j), along the reference trajectory (53). No DDS, no threads, no clock: Experiment::run_trial
// and the DDS servo (components/servo) call the same object.
//
//   inputs   set_profile(k, m_k)     the learner's feedforward for trial k (FeedforwardProfile)
//            command(j, x_hat(j))    the measured state of step j (JointState) of that trial
//   outputs  ServoOutput             u_k(j) and the m_k(j) in it (ServoCommand)
#pragma once

#include <vector>

#include "mrlc/config.h"
#include "mrlc/learning.h"  // FeedforwardProfile
#include "mrlc/servo.h"
#include "mrlc/types.h"

namespace mrlc {

struct ServoOutput {
  Vec3 command = Vec3::Zero();      ///< u_k(j)
  Vec3 feedforward = Vec3::Zero();  ///< m_k(j), the part of u_k(j) that was learned
};

class ServoKernel {
 public:
  explicit ServoKernel(const Config& config);

  /// The profile m_k of trial k (N steps); swapped in, the argument gets the previous one's buffer.
  void take_profile(int trial, FeedforwardProfile& profile);
  void set_profile(int trial, const FeedforwardProfile& profile);
  /// The trial whose profile is in use, -1 before the first.
  int profile_trial() const { return profile_trial_; }
  /// (44) at step j (0 <= j < N) of the profile's trial.
  ServoOutput command(int step, const Vec6& measured) const;

  const std::vector<Vec6>& desired() const { return desired_; }  ///< x_d(j), j = 0..N
  const ServoLaw& law() const { return law_; }
  int steps() const { return static_cast<int>(desired_.size()) - 1; }

 private:
  ServoLaw law_;
  std::vector<Vec6> desired_;
  FeedforwardProfile profile_;
  int profile_trial_ = -1;
};

}  // namespace mrlc
