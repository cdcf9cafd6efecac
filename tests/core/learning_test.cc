// The learning law (11), the impedance error (48)/(52), and the condition (16)/(50).
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>
#include <algorithm>
#include <cmath>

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
  LearningConfig config;
  config.forgetting_factor_psi = 0.1;
  config.bias_m0 = Vec3(1.0, -2.0, 0.5);
  config.L1 = Vec3(3, 4, 5);
  const ScaraModel model{PlantConfig{}};
  const LearningLaw law(config, model, kDelta, 4);
  std::vector<Vec6> x(5, Vec6::Constant(0.3)), w(4);
  FeedforwardProfile m(4), next;
  for (int j = 0; j < 4; ++j) {
    w[static_cast<std::size_t>(j)] = Vec6::Constant(0.01 * (j + 1));
    m[static_cast<std::size_t>(j)] = Vec3::Constant(j - 1.0);
  }
  law.update(x, w, m, next);
  ASSERT_EQ(next.size(), 4u);
  for (std::size_t j = 0; j < 4; ++j) {
    Vec3 expected;
    for (int i = 0; i < 3; ++i)
      expected[i] = 0.9 * m[j][i] + 0.1 * config.bias_m0[i] + config.L1[i] * w[j][i] + config.L2[i] * w[j][i + 3];
    EXPECT_LT((next[j] - expected).norm(), kRoundOff);
  }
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
      const Vec6 e = xd[j] - stack(Vec3::Constant(p) , Vec3::Constant(v));  // only entries i, i+3 used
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
  Experiment experiment(linear_plant());
  FeedforwardProfile m = experiment.learning_law().initial_profile(), next;
  TrialRecord record;
  for (int k = 0; k < 120; ++k) {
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
