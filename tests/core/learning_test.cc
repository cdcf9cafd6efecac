// The learning law (11), the impedance error (48)/(52), and the condition (16)/(50).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "mrlc/analysis.h"
#include "mrlc/experiment.h"
#include "mrlc/learning.h"
#include "mrlc/reference_model.h"

namespace mrlc {
namespace {

constexpr double kDelta = 5.0 / 244.0;
constexpr double kRoundOff = 1e-12;

TEST(ImpedanceError, VelocityRowsOf48AreEquation52) {
  const ReferenceModelConfig config;
  const ReferenceModel model = ReferenceModel::make(config, kDelta);
  const Vec6 xd = Vec6::LinSpaced(0.1, 0.6), xd_next = Vec6::LinSpaced(0.2, -0.3);
  const Vec6 x = Vec6::LinSpaced(-0.4, 0.5), x_next = Vec6::LinSpaced(0.05, 0.3);
  const Vec3 f(3.0, -0.2, 0.1);
  const Vec3 w2 = impedance_error_2(impedance_error(model, xd, xd_next, x, x_next, f));
  for (int i = 0; i < 3; ++i) {
    const double M = config.mass_Mm[i], C = config.damping_Cm[i], K = config.stiffness_Km[i];
    // (52): (th'_d(j+1) - th'(j+1)) + (D C/M - 1)(th'_d(j) - th'(j)) + D K/M (th_d(j) - th(j)) + D/M f(j)
    const double expected = (xd_next[i + 3] - x_next[i + 3]) + (kDelta * C / M - 1.0) * (xd[i + 3] - x[i + 3]) +
                            kDelta * K / M * (xd[i] - x[i]) + kDelta / M * f[i];
    EXPECT_NEAR(w2[i], expected, kRoundOff) << "joint " << i + 1;
  }
}

TEST(LearningLaw, UpdateIsEquation11) {
  // (11) with the constant gain L = [diag(L1), diag(L2)], written out row by row. Every entry of w and m
  // is distinct (per row, per joint, per step) and L1 != 0, so an L1/L2 swap, a position/velocity row
  // mix-up, a joint permutation, a step shift or a wrong psi weighting changes m_{k+1}.
  LearningConfig config;
  config.forgetting_factor_psi = 0.1;
  config.bias_m0 = Vec3(1.0, -2.0, 0.5);
  config.L1 = Vec3(3, 4, 5);
  config.L2 = Vec3(366.0, 29.0, 6.8);
  const ScaraModel model{PlantConfig{}};
  constexpr std::size_t kSteps = 4;
  const LearningLaw law(config, model, kDelta, static_cast<int>(kSteps));
  std::vector<Vec6> x(kSteps + 1), w(kSteps);
  FeedforwardProfile m(kSteps), next;
  for (std::size_t j = 0; j <= kSteps; ++j) x[j] = Vec6::LinSpaced(-0.2, 0.4) * (1.0 + 0.3 * j);
  for (std::size_t j = 0; j < kSteps; ++j) {
    for (int r = 0; r < 6; ++r)
      w[j][r] = 1e-3 * (1 + r) * (r % 2 == 0 ? 1.0 : -1.0) + 1e-4 * static_cast<double>(j * j);
    m[j] = Vec3(0.7 * j - 1.0, 2.0 - 0.3 * j, 0.05 * j + 0.9);
  }
  law.update(x, w, m, next);
  ASSERT_EQ(next.size(), kSteps);
  const double psi = config.forgetting_factor_psi;
  for (std::size_t j = 0; j < kSteps; ++j) {
    // m_{k+1}(j) = (1 - psi) m_k(j) + psi m_0 + L1 w_pos(j) + L2 w_vel(j): rows 0-2 of w are positions,
    // rows 3-5 velocities of joints 1-3.
    const Vec3 expected((1 - psi) * m[j][0] + psi * 1.0 + 3.0 * w[j][0] + 366.0 * w[j][3],
                        (1 - psi) * m[j][1] + psi * -2.0 + 4.0 * w[j][1] + 29.0 * w[j][4],
                        (1 - psi) * m[j][2] + psi * 0.5 + 5.0 * w[j][2] + 6.8 * w[j][5]);
    EXPECT_LT((next[j] - expected).norm(), kRoundOff)
        << "step " << j << ": " << next[j].transpose() << " instead of " << expected.transpose();
  }
}

TEST(LearningLaw, InertiaScaledGainIsEvaluatedAtTheStateOfTheSameStep) {
  // (11) uses L(x_hat_k(j)) with w_hat_k(j), the state of the same step j, not x_hat_k(j+1). The elbow angle
  // and so M(theta) change from step to step, so a gain taken one step late gives another m_{k+1}. The gain
  // L2 = rho K_drive^-1 M(theta) / Delta is built here from the model's inertia, with L1 = 0 (the
  // configured L1 is not used by this gain) and a drive gain that is not 1.
  LearningConfig config;
  config.gain = LearningConfig::Gain::kInertiaScaled;
  config.rho = 0.4;
  config.forgetting_factor_psi = 0.05;
  config.bias_m0 = Vec3(0.2, -0.1, 0.3);
  config.L1 = Vec3(50, 60, 70);  // ignored by the inertia-scaled gain
  PlantConfig plant;
  plant.drive_gain = Vec3(2.0, 0.5, 4.0);
  const ScaraModel model{plant};
  constexpr std::size_t kSteps = 5;
  const LearningLaw law(config, model, kDelta, static_cast<int>(kSteps));
  std::vector<Vec6> x(kSteps + 1), w(kSteps);
  FeedforwardProfile m(kSteps), next;
  for (std::size_t j = 0; j <= kSteps; ++j)
    x[j] = stack(Vec3(-0.01 * j, 0.5 + 0.2 * j, 0.4 + 0.35 * j), Vec3(0.1, -0.2 * j, 0.3));
  for (std::size_t j = 0; j < kSteps; ++j) {
    w[j] << 0.01, -0.02, 0.03, 1e-3 * (1 + j), -2e-3 + 1e-4 * j, 3e-3;
    m[j] = Vec3(1.0 + j, -0.5 * j, 0.25);
  }
  law.update(x, w, m, next);
  ASSERT_EQ(next.size(), kSteps);
  const double psi = config.forgetting_factor_psi;
  double worst_late = 0.0;  // how far the gain of x(j+1) would land: the test must be able to see it
  for (std::size_t j = 0; j < kSteps; ++j) {
    auto gain_term = [&](const Vec6& state) -> Vec3 {
      const Mat3 M = model.mass_matrix(position(state));
      return (config.rho / kDelta) * plant.drive_gain.cwiseInverse().asDiagonal() * M * w[j].tail<3>();
    };
    const Vec3 base = (1 - psi) * m[j] + psi * config.bias_m0;
    const Vec3 expected = base + gain_term(x[j]);
    EXPECT_LT((next[j] - expected).norm(), kRoundOff * (1 + expected.norm()))
        << "step " << j << ": " << next[j].transpose() << " instead of " << expected.transpose();
    worst_late = std::max(worst_late, (base + gain_term(x[j + 1]) - expected).norm());
  }
  ASSERT_GT(worst_late, 1e-3) << "the states must differ enough from step to step";
}

TEST(LearningGain, InertiaScaledGainContractsByOneMinusRho) {
  LearningConfig config;
  config.gain = LearningConfig::Gain::kInertiaScaled;
  config.rho = 0.3;
  config.forgetting_factor_psi = 0.05;
  const ScaraModel model{PlantConfig{}};
  const LearningGain gain(config, model, kDelta);
  for (double theta3 : {0.3, 1.0, 1.885, 2.5})
    EXPECT_NEAR(gain.contraction(stack(Vec3(0, 2, theta3), Vec3::Zero())), 1.0 - 0.05 - 0.3, kRoundOff);
}

TEST(LearningGain, PaperGainsTakenAsSIViolateCondition50) {
  // (54) L2 = diag(80, 80, 4000) on an arm of plausible size: ||I - L2 Delta M^-1|| >> 1.
  Config config;
  config.learning.L2 = Vec3(80, 80, 4000);
  const ConvergenceAnalysis analysis = check_before_trials(config);
  EXPECT_GT(analysis.p_bar, 1.0);
  EXPECT_FALSE(analysis.converges);
  EXPECT_NE(analysis.verdict.find("(16)"), std::string::npos) << analysis.verdict;
}

TEST(LearningGain, DefaultGainsSatisfyCondition50) {
  const ConvergenceAnalysis analysis = check_before_trials(Config{});
  EXPECT_LT(analysis.p_bar, 1.0);
}

/// A plant that is exactly linear: constant inertia (no elbow mass), no gravity, no contact, no limits.
Config linear_plant() {
  Config config;
  config.plant.link_mass_kg = Vec3(6.0, 4.0, 0.0);
  config.plant.gravity_mps2 = 0.0;
  config.plant.counterbalance_N = 0.0;
  config.plant.effort_limit = Vec3::Constant(1e9);
  config.plant.joint_lower = Vec3::Constant(-1e3);
  config.plant.joint_upper = Vec3::Constant(1e3);
  config.surface.enabled = false;
  config.learning.gain = LearningConfig::Gain::kInertiaScaled;
  return config;
}

/// The input that zeroes the velocity rows of (48) on the exactly discretised linear plant, solved step by
/// step: x(j+1) = Phi x(j) + Gamma u(j) per joint, with Phi, Gamma from the matrix exponential.
FeedforwardProfile exact_inverse_input(const Experiment& experiment) {
  const Config& config = experiment.config();
  const ScaraModel& model = experiment.plant().model();
  const Mat3 M = model.mass_matrix(Vec3::Zero());
  const ReferenceModel& reference = experiment.reference_model();
  const std::vector<Vec6>& xd = experiment.desired();
  FeedforwardProfile m_e(xd.size() - 1);
  for (int i = 0; i < 3; ++i) {
    Eigen::Matrix3d augmented = Eigen::Matrix3d::Zero();  // [A_c B_c; 0 0] Delta
    augmented(0, 1) = kDelta;
    augmented(1, 1) = -config.plant.viscous_friction[i] / M(i, i) * kDelta;
    augmented(1, 2) = config.plant.drive_gain[i] / M(i, i) * kDelta;
    const Eigen::Matrix3d phi = augmented.exp();
    double p = xd[0][i], v = xd[0][i + 3];
    for (std::size_t j = 0; j + 1 < xd.size(); ++j) {
      const Vec6 e = xd[j] - stack(Vec3::Constant(p), Vec3::Constant(v));  // only entries i, i+3 used
      const double target = xd[j + 1][i + 3] - (reference.G_m.row(i + 3) * e)(0);
      const double u = (target - phi(1, 0) * p - phi(1, 1) * v) / phi(1, 2);
      m_e[j][i] = u - config.servo.kp[i] * (xd[j][i] - p) - config.servo.kv[i] * (xd[j][i + 3] - v);
      const double p_next = phi(0, 0) * p + phi(0, 1) * v + phi(0, 2) * u;
      v = phi(1, 0) * p + phi(1, 1) * v + phi(1, 2) * u;
      p = p_next;
    }
  }
  return m_e;
}

TEST(LearningLaw, OnALinearPlantConvergesToTheExactInverseInput) {
  Config config = linear_plant();
  config.experiment.trials = 120;  // the plant starts no trial beyond the run's
  Experiment experiment(config);
  FeedforwardProfile m = experiment.learning_law().initial_profile(), next;
  TrialRecord record;
  for (int k = 0; k < config.experiment.trials; ++k) {
    experiment.run_trial(k, m, record);
    experiment.learn(record, m, next);
    m.swap(next);
  }
  const FeedforwardProfile m_e = exact_inverse_input(experiment);
  double scale = 0.0, worst = 0.0;
  for (std::size_t j = 0; j < m.size(); ++j) {
    scale = std::max(scale, m_e[j].cwiseAbs().maxCoeff());
    worst = std::max(worst, (m[j] - m_e[j]).cwiseAbs().maxCoeff());
  }
  ASSERT_GT(scale, 0.1) << "the task must need a feedforward";
  // RK4 with 20 substeps against the exact discretisation: ~1e-10 relative for this slow plant.
  constexpr double kRk4VersusExact = 1e-7;
  EXPECT_LT(worst, kRk4VersusExact * scale) << "max |m_k - m_e| = " << worst << " of " << scale;
}

}  // namespace
}  // namespace mrlc
