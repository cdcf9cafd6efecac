#include "mrlc/reference_model.h"

#include <Eigen/Eigenvalues>
#include <sstream>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace mrlc {

namespace {

/// Continuous model s_dot = A s + B f of (45) in the error state s = x_d - x.
void continuous_model(const Vec3& M, const Vec3& C, const Vec3& K, Mat6& A, Mat63& B) {
  A.setZero();
  B.setZero();
  A.topRightCorner<3, 3>().setIdentity();
  A.bottomLeftCorner<3, 3>() = (-K.array() / M.array()).matrix().asDiagonal();
  A.bottomRightCorner<3, 3>() = (-C.array() / M.array()).matrix().asDiagonal();
  B.bottomRows<3>() = (-1.0 / M.array()).matrix().asDiagonal();
}

}  // namespace

ReferenceModel ReferenceModel::make(const ReferenceModelConfig& config, double dt) {
  for (int i = 0; i < kJoints; ++i) {
    if (!(config.mass_Mm[i] > 0.0) || !(config.damping_Cm[i] >= 0.0) || !(config.stiffness_Km[i] >= 0.0)) {
      std::ostringstream msg;
      msg << "target impedance of joint " << i + 1 << " must have M_m > 0, C_m >= 0, K_m >= 0 (got "
          << config.mass_Mm[i] << ", " << config.damping_Cm[i] << ", " << config.stiffness_Km[i] << ")";
      throw std::invalid_argument(msg.str());
    }
  }
  if (!(dt > 0.0)) throw std::invalid_argument("control period Delta must be positive");

  ReferenceModel model;
  model.mass_Mm = config.mass_Mm;
  model.damping_Cm = config.damping_Cm;
  model.stiffness_Km = config.stiffness_Km;
  model.dt = dt;

  Mat6 A;
  Mat63 B;
  continuous_model(config.mass_Mm, config.damping_Cm, config.stiffness_Km, A, B);
  if (config.discretisation == ReferenceModelConfig::Discretisation::kEuler) {
    // (49): G_m = I + Delta A, H_m = Delta B.
    model.G_m = Mat6::Identity() + dt * A;
    model.H_m = dt * B;
  } else {
    // Exact zero-order hold: exp([A B; 0 0] Delta) = [G_m H_m; 0 I].
    Eigen::Matrix<double, 9, 9> augmented = Eigen::Matrix<double, 9, 9>::Zero();
    augmented.topLeftCorner<6, 6>() = A * dt;
    augmented.topRightCorner<6, 3>() = B * dt;
    const Eigen::Matrix<double, 9, 9> phi = augmented.exp();
    model.G_m = phi.topLeftCorner<6, 6>();
    model.H_m = phi.topRightCorner<6, 3>();
  }

  // Each joint is its own 2x2 block; name the first one that is not asymptotically stable.
  for (int i = 0; i < kJoints; ++i) {
    Eigen::Matrix2d block;
    block << model.G_m(i, i), model.G_m(i, i + 3), model.G_m(i + 3, i), model.G_m(i + 3, i + 3);
    const double radius = block.eigenvalues().cwiseAbs().maxCoeff();
    if (!(radius < 1.0)) {
      std::ostringstream msg;
      msg << "reference model of joint " << i + 1 << " is not asymptotically stable: spectral radius of G_m is "
          << radius << " >= 1 at Delta = " << dt << " s (M_m = " << config.mass_Mm[i]
          << ", C_m = " << config.damping_Cm[i] << ", K_m = " << config.stiffness_Km[i]
          << "); choose a slower target impedance, or the zero-order-hold discretisation";
      throw std::invalid_argument(msg.str());
    }
  }
  return model;
}

double ReferenceModel::spectral_radius() const { return G_m.eigenvalues().cwiseAbs().maxCoeff(); }

}  // namespace mrlc
