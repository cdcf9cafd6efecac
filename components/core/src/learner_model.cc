#include "mrlc/learner_model.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace mrlc {

ContactBelief fit_contact(const std::vector<Vec6>& measured, const std::vector<Vec3>& force_measured,
                          const ContactBelief& fallback) {
  const std::size_t n = std::min(measured.size(), force_measured.size());
  double f_max = 0.0;
  for (std::size_t j = 0; j < n; ++j) f_max = std::max(f_max, force_measured[j][0]);
  // Small forces are the least informative (the onset is where noise is relatively largest): a fifth of
  // the peak keeps the loaded part of the contact, where the local stiffness k e d^(e-1) is observable.
  const double threshold = 0.2 * f_max;
  const double inverse_exponent = 1.0 / fallback.surface.exponent;
  double s1 = 0, sz = 0, sy = 0, szz = 0, szy = 0;
  int count = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const double f = force_measured[j][0];
    if (!(f > threshold) || !(f > 0.0)) continue;
    const double z = measured[j][0], y = std::pow(f, inverse_exponent);
    s1 += 1;
    sz += z;
    sy += y;
    szz += z * z;
    szy += z * y;
    ++count;
  }
  constexpr int kMinimumSamples = 8;
  if (count < kMinimumSamples) return fallback;
  const double mean_z = sz / s1, mean_y = sy / s1;
  const double var_z = szz / s1 - mean_z * mean_z;
  if (!(var_z > 0.0)) return fallback;
  const double slope = (szy / s1 - mean_z * mean_y) / var_z;  // -k^(1/e)
  if (!(slope < 0.0) || !std::isfinite(slope)) return fallback;
  const double intercept = mean_y - slope * mean_z;  // k^(1/e) h
  ContactBelief belief = fallback;
  belief.surface.stiffness = std::pow(-slope, fallback.surface.exponent);
  belief.height_m = -intercept / slope;
  belief.fitted = true;
  belief.samples = count;
  if (!std::isfinite(belief.surface.stiffness) || !std::isfinite(belief.height_m)) return fallback;
  return belief;
}

LearnerModel::LearnerModel(const PlantConfig& plant, const ServoConfig& servo, double dt, int substeps)
    : model_(plant), servo_(servo), dt_(dt), substeps_(substeps) {}

Vec3 LearnerModel::force(const Vec6& x, const ContactBelief& contact, Mat36* dfdx) const {
  const ContactSurface surface(contact.surface);
  const Vec3 f = surface.force(position(x), velocity(x), contact.height_m);
  if (dfdx != nullptr) {
    dfdx->setZero();
    const double d = contact.height_m - x[0];
    if (f[0] > 0.0 && d > 0.0) {  // f1 = k d^e + lambda d^e d_dot, d_dot = -z1_dot
      const double e = contact.surface.exponent, d_pow = std::pow(d, e);
      const double d_dot = -x[3];
      const double df_dd = e * std::pow(d, e - 1.0) * (contact.surface.stiffness + contact.surface.damping * d_dot);
      (*dfdx)(0, 0) = -df_dd;
      (*dfdx)(0, 3) = -contact.surface.damping * d_pow;
    }
  }
  return f;
}

Vec6 LearnerModel::derivative(const Vec6& x, const Vec3& effort, const ContactBelief& contact, Mat6* J,
                              Mat63* G) const {
  const Vec3 theta = position(x), theta_dot = velocity(x);
  Mat36 dfdx;
  const Vec3 f = force(x, contact, J != nullptr ? &dfdx : nullptr);
  // The value exactly as Plant::derivative computes it.
  const Vec3 acceleration = model_.acceleration(theta, theta_dot, effort, f);
  if (J != nullptr) {
    const PlantConfig& p = model_.config();
    const Mat3 M = model_.mass_matrix(theta);
    const Mat3 M_inverse = M.inverse();
    // theta_ddot = M^-1 r, r = tau + f + tau_limit - V - B theta_dot:
    //   d theta_ddot / d theta = M^-1 (dr/dtheta - dM/dtheta3 theta_ddot e3^T), d / d theta_dot = M^-1 dr/dtheta_dot.
    Mat3 dr_dtheta = dfdx.leftCols<kJoints>(), dr_dtheta_dot = dfdx.rightCols<kJoints>();
    dr_dtheta_dot.diagonal() -= p.viscous_friction;
    for (int i = 0; i < kJoints; ++i) {  // end stops (scara.h): a spring-damper only while it pushes
      const bool below = theta[i]<p.joint_lower[i], above = theta[i]> p.joint_upper[i];
      const double push =
          below   ? p.limit_stiffness[i] * (p.joint_lower[i] - theta[i]) - p.limit_damping[i] * theta_dot[i]
          : above ? p.limit_stiffness[i] * (theta[i] - p.joint_upper[i]) + p.limit_damping[i] * theta_dot[i]
                  : 0.0;
      if ((below || above) && push > 0.0) {
        dr_dtheta(i, i) -= p.limit_stiffness[i];
        dr_dtheta_dot(i, i) -= p.limit_damping[i];
      }
    }
    // Coriolis terms of (40): h = m3 a2 a3 sin(theta3), v2 = -h (theta3_dot^2 + 2 theta2_dot theta3_dot), v3 = h
    // theta2_dot^2.
    const double m3a2a3 = p.link_mass_kg[2] * p.link2_length_m * p.link3_length_m;
    const double h = m3a2a3 * std::sin(theta[2]), dh = m3a2a3 * std::cos(theta[2]);
    const double t2 = theta_dot[1], t3 = theta_dot[2];
    dr_dtheta(1, 2) += dh * (t3 * t3 + 2.0 * t2 * t3);
    dr_dtheta(2, 2) -= dh * t2 * t2;
    dr_dtheta_dot(1, 1) += 2.0 * h * t3;
    dr_dtheta_dot(1, 2) += h * (2.0 * t3 + 2.0 * t2);
    dr_dtheta_dot(2, 1) -= 2.0 * h * t2;
    // dM/dtheta3 of (40): m22' = -2 m3 a2 a3 sin(theta3), m23' = m32' = -m3 a2 a3 sin(theta3).
    Mat3 dM = Mat3::Zero();
    dM(1, 1) = -2.0 * h;
    dM(1, 2) = dM(2, 1) = -h;
    dr_dtheta.col(2) -= dM * acceleration;
    J->setZero();
    J->topRightCorner<kJoints, kJoints>().setIdentity();
    J->bottomLeftCorner<kJoints, kJoints>() = M_inverse * dr_dtheta;
    J->bottomRightCorner<kJoints, kJoints>() = M_inverse * dr_dtheta_dot;
    if (G != nullptr) {
      G->setZero();
      G->bottomRows<kJoints>() = M_inverse;
    }
  }
  return stack(theta_dot, acceleration);
}

Vec6 LearnerModel::advance(const Vec6& x, const Vec3& command, const ContactBelief& contact, Mat6* dx,
                           Mat63* du) const {
  const Vec3 effort = model_.effort(command);
  const double h = dt_ / substeps_;
  Vec6 state = x;
  if (dx == nullptr) {  // the same arithmetic as Plant::advance
    for (int i = 0; i < substeps_; ++i) {
      const Vec6 k1 = derivative(state, effort, contact, nullptr, nullptr);
      const Vec6 k2 = derivative(state + 0.5 * h * k1, effort, contact, nullptr, nullptr);
      const Vec6 k3 = derivative(state + 0.5 * h * k2, effort, contact, nullptr, nullptr);
      const Vec6 k4 = derivative(state + h * k3, effort, contact, nullptr, nullptr);
      state += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    return state;
  }
  // Sensitivities Phi = d state / d [x, tau] carried through each RK4 stage: dk = J(stage) dstage + G(stage).
  using Mat69 = Eigen::Matrix<double, kState, kState + kJoints>;
  Mat69 phi = Mat69::Zero();
  phi.leftCols<kState>().setIdentity();
  Mat6 J;
  Mat63 G;
  auto stage = [&](const Vec6& s, const Mat69& ds, Vec6& k, Mat69& dk) {
    k = derivative(s, effort, contact, &J, &G);
    dk.noalias() = J * ds;
    dk.rightCols<kJoints>() += G;
  };
  Vec6 k1, k2, k3, k4;
  Mat69 d1, d2, d3, d4;
  for (int i = 0; i < substeps_; ++i) {
    stage(state, phi, k1, d1);
    stage(state + 0.5 * h * k1, phi + 0.5 * h * d1, k2, d2);
    stage(state + 0.5 * h * k2, phi + 0.5 * h * d2, k3, d3);
    stage(state + h * k3, phi + h * d3, k4, d4);
    state += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    phi += (h / 6.0) * (d1 + 2.0 * d2 + 2.0 * d3 + d4);
  }
  *dx = phi.leftCols<kState>();
  if (du != nullptr) {
    // tau = clamp(K_drive u): a saturated drive does not respond to its command.
    const PlantConfig& p = model_.config();
    Vec3 dtau_du;
    for (int i = 0; i < kJoints; ++i)
      dtau_du[i] = std::abs(p.drive_gain[i] * command[i]) <= p.effort_limit[i] ? p.drive_gain[i] : 0.0;
    *du = phi.rightCols<kJoints>() * dtau_du.asDiagonal();
  }
  return state;
}

Vec6 LearnerModel::step(const Vec6& x, const Vec6& desired, const Vec3& feedforward, const ContactBelief& contact,
                        Mat6* A, Mat63* B) const {
  const Vec3 command = servo_.command(desired, x, feedforward);
  if (A == nullptr) return advance(x, command, contact);
  Mat6 dx;
  Mat63 du;
  const Vec6 next = advance(x, command, contact, &dx, &du);
  // u = K_p (theta_d - theta) + K_v (theta_d_dot - theta_dot) + m: du/dx = -[K_p, K_v], du/dm = I.
  Mat36 du_dx = Mat36::Zero();
  du_dx.leftCols<kJoints>().diagonal() = -servo_.kp();
  du_dx.rightCols<kJoints>().diagonal() = -servo_.kv();
  *A = dx + du * du_dx;
  if (B != nullptr) *B = du;
  return next;
}

}  // namespace mrlc
