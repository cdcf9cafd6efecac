// The learning law (11) and the impedance error (48), from measured signals only.
//
//   w_hat_k(j)   = (x_d(j+1) - x_hat_k(j+1)) - G_m (x_d(j) - x_hat_k(j)) - H_m f_hat_k(j)          (48)/(10)
//   m_{k+1}(j)   = (1 - psi) m_k(j) + psi m_0(j) + L(x_hat_k(j)) w_hat_k(j)                         (11)
//
// With L = [L1, L2], L1 = 0, psi = 0 and Euler G_m, H_m (49) this is the impedance form (51)-(52): the
// velocity rows of (48) are w_hat_2 of (52). The gain is either constant diagonal (as (54)) or scaled by
// the inertia the controller believes, L2(theta) = rho K_drive^-1 M(theta) / Delta, which makes
// (1 - psi) I - L nu = (1 - psi - rho) I exactly for the Euler nu of (43).
#pragma once

#include <vector>

#include "mrlc/config.h"
#include "mrlc/reference_model.h"
#include "mrlc/scara.h"
#include "mrlc/trial_record.h"  // FeedforwardProfile
#include "mrlc/types.h"

namespace mrlc {

/// (48) for one step.
inline Vec6 impedance_error(const ReferenceModel& model, const Vec6& desired, const Vec6& desired_next,
                            const Vec6& measured, const Vec6& measured_next, const Vec3& force_measured) {
  return (desired_next - measured_next) - model.G_m * (desired - measured) - model.H_m * force_measured;
}

/// Velocity rows of (48): w_hat_2 of (52), the impedance error the paper plots [m/s, rad/s, rad/s].
inline Vec3 impedance_error_2(const Vec6& w) { return w.tail<kJoints>(); }

/// w_hat_k(j) of (48) for every step of a record, from its measured signals (the learner's and the logger's).
inline void compute_impedance_error(const ReferenceModel& model, TrialRecord& record) {
  for (std::size_t j = 0; j < record.impedance_error.size(); ++j)
    record.impedance_error[j] = impedance_error(model, record.desired[j], record.desired[j + 1], record.measured[j],
                                                record.measured[j + 1], record.force_measured[j]);
}

class LearningGain {
 public:
  LearningGain(const LearningConfig& config, const ScaraModel& model, double dt);
  /// L(x) in R^{3x6} at a measured state.
  Mat36 operator()(const Vec6& x) const;
  /// nu(x) of (43) for the Euler model: [0; Delta M^-1(theta) K_drive] (command to state).
  Mat63 nu(const Vec6& x) const;
  /// Left side of (16)/(50) at a state: || (1 - psi) I - L(x) nu(x) ||_2.
  double contraction(const Vec6& x) const;

 private:
  LearningConfig config_;
  ScaraModel model_;  // the inertia the controller believes (here: the simulated arm's)
  double dt_;
};

class LearningLaw {
 public:
  LearningLaw(const LearningConfig& config, const ScaraModel& model, double dt, int steps);

  /// m_0(j), the bias of (11) and the feedforward of trial 0.
  FeedforwardProfile initial_profile() const { return FeedforwardProfile(steps_, config_.bias_m0); }
  /// (11): next from current, given the trial's measured states x_hat(0..N) and impedance errors w_hat(0..N-1).
  void update(const std::vector<Vec6>& measured, const std::vector<Vec6>& impedance_errors,
              const FeedforwardProfile& current, FeedforwardProfile& next) const;
  /// p_bar of (16) along the given measured states (steps 0..N-1).
  double p_bar(const std::vector<Vec6>& measured) const;
  const LearningGain& gain() const { return gain_; }
  double forgetting_factor() const { return config_.forgetting_factor_psi; }

 private:
  LearningConfig config_;
  LearningGain gain_;
  int steps_;
};

}  // namespace mrlc
