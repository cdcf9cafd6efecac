#include "mrlc/learning.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>

namespace mrlc {

LearningGain::LearningGain(const LearningConfig& config, const ScaraModel& model, double dt)
    : config_(config), model_(model), dt_(dt) {}

Mat36 LearningGain::operator()(const Vec6& x) const {
  Mat36 L = Mat36::Zero();
  if (config_.gain == LearningConfig::Gain::kConstant) {
    L.leftCols<kJoints>() = config_.L1.asDiagonal();
    L.rightCols<kJoints>() = config_.L2.asDiagonal();
  } else {
    const Vec3 inverse_drive = model_.config().drive_gain.cwiseInverse();
    L.rightCols<kJoints>() = (config_.rho / dt_) * inverse_drive.asDiagonal() * model_.mass_matrix(position(x));
  }
  return L;
}

Mat63 LearningGain::nu(const Vec6& x) const {
  Mat63 n = Mat63::Zero();
  const Mat3 M = model_.mass_matrix(position(x));
  n.bottomRows<kJoints>() = dt_ * M.inverse() * model_.config().drive_gain.asDiagonal();
  return n;
}

double LearningGain::contraction(const Vec6& x) const {
  const Mat3 A = (1.0 - config_.forgetting_factor_psi) * Mat3::Identity() - (*this)(x)*nu(x);
  return Eigen::JacobiSVD<Mat3>(A).singularValues()(0);
}

LearningLaw::LearningLaw(const LearningConfig& config, const ScaraModel& model, double dt, int steps)
    : config_(config), gain_(config, model, dt), steps_(steps) {}

void LearningLaw::update(const std::vector<Vec6>& measured, const std::vector<Vec6>& impedance_errors,
                         const FeedforwardProfile& current, FeedforwardProfile& next) const {
  const double psi = config_.forgetting_factor_psi;
  next.resize(static_cast<std::size_t>(steps_));
  for (std::size_t j = 0; j < next.size(); ++j)
    next[j] = (1.0 - psi) * current[j] + psi * config_.bias_m0 + gain_(measured[j]) * impedance_errors[j];
}

double LearningLaw::p_bar(const std::vector<Vec6>& measured) const {
  double worst = 0.0;
  for (int j = 0; j < steps_; ++j) worst = std::max(worst, gain_.contraction(measured[static_cast<std::size_t>(j)]));
  return worst;
}

}  // namespace mrlc
