#include "mrlc/lifted_system.h"

#include <Eigen/Cholesky>
#include <cmath>

namespace mrlc {

void LiftedSystem::resize(int steps) {
  const auto n = static_cast<std::size_t>(steps);
  A.resize(n);
  B.resize(n);
  C.resize(n);
  D.resize(n);
}

Profile LiftedSystem::apply(const Profile& v) const {
  Profile out(v.size());
  Vec6 x = Vec6::Zero();
  for (std::size_t j = 0; j < A.size(); ++j) {
    out[j] = C[j] * x + D[j] * v[j];
    x = A[j] * x + B[j] * v[j];
  }
  return out;
}

Profile LiftedSystem::apply_transpose(const Profile& v) const {
  // Adjoint recursion, backwards in time: p(j) = A_j' p(j+1) + C_j' v(j), (P' v)(j) = D_j' v(j) + B_j' p(j+1).
  Profile out(v.size());
  Vec6 p = Vec6::Zero();
  for (std::size_t j = A.size(); j-- > 0;) {
    out[j] = D[j].transpose() * v[j] + B[j].transpose() * p;
    p = A[j].transpose() * p + C[j].transpose() * v[j];
  }
  return out;
}

Eigen::MatrixXd LiftedSystem::dense() const {
  const int N = steps();
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(kJoints * N, kJoints * N);
  for (int l = 0; l < N; ++l) {
    const auto sl = static_cast<std::size_t>(l);
    P.block<kJoints, kJoints>(kJoints * l, kJoints * l) = D[sl];
    Mat63 x = B[sl];  // dx(l+1) per unit dm(l)
    for (int j = l + 1; j < N; ++j) {
      const auto s = static_cast<std::size_t>(j);
      P.block<kJoints, kJoints>(kJoints * j, kJoints * l) = C[s] * x;
      x = A[s] * x;
    }
  }
  return P;
}

bool solve_norm_optimal(const LiftedSystem& system, const Mat3& Q, const Mat3& R, const Profile& e, const Profile& g,
                        Profile& u) {
  // The cost-to-go from step j on is dx' S_j dx / 2 + s_j' dx + const: a backward recursion over the steps
  // (the dynamic-programming form of the normal equations (P'QP + R) u = -(P'Q e + R g)), then the optimal
  // u_j = -K_j dx(j) - k_j forwards. O(N) small dense products, never a 3N x 3N matrix.
  const int N = system.steps();
  std::vector<Mat36> K(static_cast<std::size_t>(N));
  std::vector<Vec3> k(static_cast<std::size_t>(N));
  Mat6 S = Mat6::Zero();
  Vec6 s = Vec6::Zero();
  for (int j = N - 1; j >= 0; --j) {
    const auto i = static_cast<std::size_t>(j);
    const Mat6& A = system.A[i];
    const Mat63& B = system.B[i];
    const Mat36& C = system.C[i];
    const Mat3& D = system.D[i];
    const Mat63 SB = S * B;
    const Mat63 QCt_D = C.transpose() * (Q * D);  // C'QD
    const Mat3 Quu = D.transpose() * Q * D + R + B.transpose() * SB;
    const Mat63 Qxu = QCt_D + A.transpose() * SB;
    const Mat6 Qxx = C.transpose() * Q * C + A.transpose() * S * A;
    const Vec3 qu = D.transpose() * (Q * e[i]) + R * g[i] + B.transpose() * s;
    const Vec6 qx = C.transpose() * (Q * e[i]) + A.transpose() * s;
    const Eigen::LLT<Mat3> factor(Quu);
    if (factor.info() != Eigen::Success) return false;
    K[i] = factor.solve(Qxu.transpose());
    k[i] = factor.solve(qu);
    S = Qxx - Qxu * K[i];
    S = 0.5 * (S + S.transpose()).eval();
    s = qx - Qxu * k[i];
    if (!S.allFinite() || !s.allFinite()) return false;
  }
  u.resize(static_cast<std::size_t>(N));
  Vec6 x = Vec6::Zero();
  for (int j = 0; j < N; ++j) {
    const auto i = static_cast<std::size_t>(j);
    u[i] = -K[i] * x - k[i];
    x = system.A[i] * x + system.B[i] * u[i];
  }
  return true;
}

double lifted_gain_squared(const LiftedSystem& system, const Mat3& Q, int iterations) {
  Profile v(static_cast<std::size_t>(system.steps()), Vec3::Ones());
  double eigenvalue = 0.0;
  for (int it = 0; it < iterations; ++it) {
    double norm = 0.0;
    for (const Vec3& x : v) norm += x.squaredNorm();
    norm = std::sqrt(norm);
    if (!(norm > 0.0) || !std::isfinite(norm)) return eigenvalue;
    for (Vec3& x : v) x /= norm;
    Profile w = system.apply(v);
    for (Vec3& x : w) x = Q * x;
    Profile next = system.apply_transpose(w);
    double rayleigh = 0.0;  // v' P'QP v with |v| = 1
    for (std::size_t j = 0; j < v.size(); ++j) rayleigh += v[j].dot(next[j]);
    eigenvalue = rayleigh;
    v.swap(next);
  }
  return eigenvalue;
}

}  // namespace mrlc
