// The lifted map P from the feedforward m to the impedance error w_hat_2 of a trial, kept in its causal
// state-space form instead of as a dense 3N x 3N matrix:
//
//   dx(j+1) = A_j dx(j) + B_j dm(j),   dw(j) = C_j dx(j) + D_j dm(j),   dx(0) = 0,   j = 0..N-1
//
// so dw = P dm with P block lower-triangular, P_jj = D_j, P_jl = C_j A_{j-1} ... A_{l+1} B_l (l < j). For
// the impedance error (48)/(52) linearised along a trajectory, C_j = [G_m - H_m F_j - A_j]_velocity rows and
// D_j = -[B_j]_velocity rows (F_j = df/dx, the contact). Everything here costs O(N n^3) with n = 6:
//
//   - apply, apply_transpose: P v and P^T v (forward and adjoint recursions);
//   - solve_norm_optimal: the norm-optimal update (Amann, Owens, Rogers) of one trial
//         argmin_u  sum_j |e_j + (P u)_j|_Q^2 + |u_j + g_j|_R^2
//     by a backward Riccati recursion and a forward pass, i.e. u = -(P^T Q P + R)^-1 (P^T Q e + R g) without
//     forming or factoring the 3N x 3N matrix;
//   - dense: P itself, for tests and the analysis.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mrlc/types.h"

namespace mrlc {

using Profile = std::vector<Vec3>;  ///< a sequence over the steps of a trial, j = 0..N-1

struct LiftedSystem {
  std::vector<Mat6> A;
  std::vector<Mat63> B;
  std::vector<Mat36> C;
  std::vector<Mat3> D;

  void resize(int steps);
  int steps() const { return static_cast<int>(A.size()); }

  /// P v.
  Profile apply(const Profile& v) const;
  /// P^T v.
  Profile apply_transpose(const Profile& v) const;
  /// P as a dense 3N x 3N matrix (O(N^2) memory: tests and analysis only).
  Eigen::MatrixXd dense() const;
};

/// argmin_u sum_j (e_j + (P u)_j)' Q (e_j + (P u)_j) + (u_j + g_j)' R (u_j + g_j); Q >= 0, R > 0 constant.
/// Returns false (u untouched) if a Riccati step is not positive definite or not finite.
bool solve_norm_optimal(const LiftedSystem& system, const Mat3& Q, const Mat3& R, const Profile& e, const Profile& g,
                        Profile& u);

/// ||Q^(1/2) P||_2^2, the largest eigenvalue of P^T Q P, by power iteration from a fixed start.
double lifted_gain_squared(const LiftedSystem& system, const Mat3& Q, int iterations);

}  // namespace mrlc
