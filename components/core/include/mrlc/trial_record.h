// The signals of one trial and its per-trial figures: what the plant, the servo and the sensors produce
// (TrialRecord), what the learner computes from it (TrialSummary), and what the logger writes.
#pragma once

#include <vector>

#include "mrlc/types.h"

namespace mrlc {

using FeedforwardProfile = std::vector<Vec3>;  ///< m_k(j), j = 0..N-1 [u]

/// Every signal of one trial; buffers are sized once (N + 1 samples of state, N of input).
struct TrialRecord {
  int trial = 0;
  double surface_height = 0.0;        ///< x_s of this trial [m]
  std::vector<Vec6> desired;          ///< x_d(j), j = 0..N
  std::vector<Vec6> true_state;       ///< x_k(j), j = 0..N
  std::vector<Vec6> measured;         ///< x_hat_k(j), j = 0..N
  std::vector<Vec3> force_true;       ///< f_k(j), j = 0..N [N]
  std::vector<Vec3> force_measured;   ///< f_hat_k(j), j = 0..N [N]
  std::vector<Vec3> command;          ///< u_k(j), j = 0..N-1 [u]
  std::vector<Vec3> feedforward;      ///< m_k(j), j = 0..N-1 [u]
  std::vector<Vec6> impedance_error;  ///< w_hat_k(j) of (48), j = 0..N-1

  void resize(int steps);
  int steps() const { return static_cast<int>(command.size()); }
};

/// The per-trial figures of the live table and summary.csv.
struct TrialSummary {
  int trial = 0;
  Vec3 w_inf = Vec3::Zero();       ///< sup_j |w_hat_2(j)| per joint, (52), from measurements [m/s, rad/s, rad/s]
  Vec3 w_true_inf = Vec3::Zero();  ///< the same from the true state and force (w_2 only: (17) bounds all six rows of w)
  Vec3 e_inf = Vec3::Zero();       ///< sup_j |theta_d(j) - theta_hat(j)| per joint [m, rad, rad]
  double f_max = 0.0;              ///< max true contact force f1 [N]
  int contact_first_step = -1;     ///< first step with f1 > 0, -1 if none
  int contact_last_step = -1;      ///< last step with f1 > 0, -1 if none
  double p_bar = 0.0;              ///< left side of (16) along the measured states of the trial

  /// Every figure equal (a repeated summary is the same one; a differing one has another writer).
  bool operator==(const TrialSummary& o) const {
    return trial == o.trial && w_inf == o.w_inf && w_true_inf == o.w_true_inf && e_inf == o.e_inf && f_max == o.f_max &&
           contact_first_step == o.contact_first_step && contact_last_step == o.contact_last_step && p_bar == o.p_bar;
  }
  bool operator!=(const TrialSummary& o) const { return !(*this == o); }
};

}  // namespace mrlc
