// Convergence analysis of the learning loop, from the plant linearised along a visited trajectory.
//
// 1. p_bar: the left side of (16)/(50), max_j || (1 - psi) I - L(x_hat(j)) nu(x_hat(j)) ||_2, with the
//    Euler nu of (43). The theorem needs p_bar < 1; it bounds the alpha-norm (13), which says nothing
//    about how large the sup-norm of the error grows before it shrinks.
// 2. The lifted trial-to-trial map. Linearising the closed loop (servo (44) + sampled plant + contact) along
//    the trajectory gives, per step, dx(j+1) = A_j dx(j) + B_j dm(j) and df(j) = F_j dx(j). The impedance
//    error (48) then depends on the whole feedforward profile through a block lower-triangular matrix P,
//    dw = P dm, and the learning law (11) moves the error from trial to trial by
//        dw_{k+1} = T dw_k,   T = (1 - psi) I + P L,   L = blockdiag(L(x_hat(j)))            (3N x 3N)
//    (the velocity rows of w only, when L1 = 0; all six rows otherwise). For the trajectory-ILC baseline
//    (learning.law: trajectory) w is the tracking error x_d(j+1) - x(j+1) and the same construction holds
//    with G_m - H_m F_j replaced by zero. Since T is block lower-triangular, its spectral radius is that of
//    its diagonal blocks (taken in input space, (1 - psi) I + L_j P_jj, which leaves out the rows m(j)
//    cannot move), but its powers can grow enormously before they decay. The analysis reports ||T||_inf and iterates
//    the observed error under T over the next trials: the predicted sup-norm of w per trial, its peak growth and where
//    it ends.
// Convergence is predicted when p_bar < 1, the spectral radius is < 1, the peak growth stays within
// growth_limit and the error at the horizon is below where it started. A number that is not finite where
// it arises (the analysed trial, the linearisation, the lifted map, its figures) makes the verdict
// "numerically unstable: <where>", with converges false and the figures NaN: no verdict is ever drawn from
// NaNs (which fail every comparison). An error that overflows under T within the horizon is transient growth.
#pragma once

#include <memory>

#include <string>
#include <vector>

#include "mrlc/config.h"
#include "mrlc/experiment.h"
#include "mrlc/types.h"

namespace mrlc {

struct ConvergenceAnalysis {
  double p_bar = 0.0;                  ///< (16) along the visited states
  double lifted_inf_norm = 0.0;        ///< ||T||_inf, induced infinity-norm (NaN when not formed)
  bool lifted_inf_norm_formed = true;  ///< false for the model-based law, whose T is applied, not formed
  double lifted_spectral_radius =
      0.0;                          ///< max |eig| of the diagonal blocks, in input space; model-based: power iteration
  int lifted_dimension = 0;         ///< rows of T (3N or 6N)
  std::vector<Vec3> predicted_sup;  ///< sup_j |(T^k w_0)_2(j)| per joint, k = 0..horizon (0: observed)
  double peak_growth = 0.0;         ///< max over joints and k of predicted_sup[k] / predicted_sup[0]
  int peak_trial = 0;               ///< the k of that maximum
  int peak_joint = 0;               ///< the joint (1..3) of that maximum
  double horizon_ratio = 0.0;       ///< max over joints of predicted_sup[H] / predicted_sup[0]
  bool converges = false;
  std::string verdict;  ///< one line: why convergence is or is not predicted
};

/// Analyses the loop along a recorded trial (its true states and surface), starting from its observed
/// impedance error. Cost: about 20 trials' worth of plant steps plus O(N^2) matrix work.
ConvergenceAnalysis analyse_convergence(const Experiment& experiment, const TrialRecord& record,
                                        const AnalysisConfig& config);

/// Runs a nominal trial 0 (no noise, no disturbance, m_0) and analyses along it: the check before trials.
/// This one on the analytic engine (plant.h), whatever plant.engine says.
ConvergenceAnalysis check_before_trials(const Config& config);
/// The same on the given engine, which simulates nominal(config) (make_physics_engine, components/plant).
ConvergenceAnalysis check_before_trials(const Config& config, std::unique_ptr<PhysicsEngine> engine);

}  // namespace mrlc
