// The discretised target impedance: (49) by Euler, and the exact zero-order hold against its closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "mrlc/reference_model.h"

namespace mrlc {
namespace {

constexpr double kDelta = 5.0 / 244.0;
// The matrix exponential (scaling and squaring, Pade) is accurate to a few ulps of its entries.
constexpr double kExpmAccuracy = 1e-12;

TEST(ReferenceModel, EulerIsEquation49) {
  const ReferenceModelConfig config;
  const ReferenceModel model = ReferenceModel::make(config, kDelta);
  for (int i = 0; i < 3; ++i) {
    const double M = config.mass_Mm[i], C = config.damping_Cm[i], K = config.stiffness_Km[i];
    EXPECT_EQ(model.G_m(i, i), 1.0);
    EXPECT_EQ(model.G_m(i, i + 3), kDelta);
    EXPECT_DOUBLE_EQ(model.G_m(i + 3, i), -kDelta * K / M);
    EXPECT_DOUBLE_EQ(model.G_m(i + 3, i + 3), 1.0 - kDelta * C / M);
    EXPECT_DOUBLE_EQ(model.H_m(i + 3, i), -kDelta / M);
    EXPECT_EQ(model.H_m(i, i), 0.0);
  }
  // No coupling between joints: the target is diagonal.
  EXPECT_EQ(model.G_m(0, 1), 0.0);
  EXPECT_EQ(model.G_m(3, 4), 0.0);
  EXPECT_EQ(model.H_m(3, 1), 0.0);
}

/// Closed-form free and forced response over one period of M e'' + C e' + K e = -f, underdamped.
struct SecondOrder {
  double M, C, K;
  double wn() const { return std::sqrt(K / M); }
  double zeta() const { return C / (2.0 * std::sqrt(K * M)); }
  double wd() const { return wn() * std::sqrt(1.0 - zeta() * zeta()); }
  /// e(t), e'(t) from e(0) = e0, e'(0) = v0 with a constant f.
  std::pair<double, double> at(double t, double e0, double v0, double f) const {
    const double e_static = -f / K;  // equilibrium under constant f
    const double a = e0 - e_static, s = zeta() * wn();
    const double b = (v0 + s * a) / wd();
    const double decay = std::exp(-s * t);
    const double e = e_static + decay * (a * std::cos(wd() * t) + b * std::sin(wd() * t));
    const double v = decay * ((-s * a + wd() * b) * std::cos(wd() * t) + (-s * b - wd() * a) * std::sin(wd() * t));
    return {e, v};
  }
};

TEST(ReferenceModel, ZeroOrderHoldMatchesTheClosedForm) {
  ReferenceModelConfig config;
  config.discretisation = ReferenceModelConfig::Discretisation::kZeroOrderHold;
  const ReferenceModel model = ReferenceModel::make(config, kDelta);
  for (int i = 0; i < 3; ++i) {
    const SecondOrder joint{config.mass_Mm[i], config.damping_Cm[i], config.stiffness_Km[i]};
    ASSERT_LT(joint.zeta(), 1.0);
    const auto [e_e, v_e] = joint.at(kDelta, 1.0, 0.0, 0.0);  // column of e(0)
    const auto [e_v, v_v] = joint.at(kDelta, 0.0, 1.0, 0.0);  // column of e'(0)
    const auto [e_f, v_f] = joint.at(kDelta, 0.0, 0.0, 1.0);  // column of f
    EXPECT_NEAR(model.G_m(i, i), e_e, kExpmAccuracy);
    EXPECT_NEAR(model.G_m(i + 3, i), v_e, kExpmAccuracy);
    EXPECT_NEAR(model.G_m(i, i + 3), e_v, kExpmAccuracy);
    EXPECT_NEAR(model.G_m(i + 3, i + 3), v_v, kExpmAccuracy);
    EXPECT_NEAR(model.H_m(i, i), e_f, kExpmAccuracy);
    EXPECT_NEAR(model.H_m(i + 3, i), v_f, kExpmAccuracy);
  }
}

TEST(ReferenceModel, EulerIsTheFirstOrderTruncationOfTheExactModel) {
  // exp(A dt) - (I + A dt) = A^2 dt^2 / 2 + O(dt^3): ten times smaller dt, a hundred times smaller gap.
  ReferenceModelConfig zoh;
  zoh.discretisation = ReferenceModelConfig::Discretisation::kZeroOrderHold;
  auto gap = [&](double dt) {
    return (ReferenceModel::make(ReferenceModelConfig{}, dt).G_m - ReferenceModel::make(zoh, dt).G_m).norm();
  };
  constexpr double kThirdOrderTerms = 0.05;  // relative size of the O(dt^3) terms at dt = 1e-3..1e-4
  EXPECT_NEAR(gap(1e-3) / gap(1e-4), 100.0, 100.0 * kThirdOrderTerms);
}

TEST(ReferenceModel, RestInContactHasTheSignOf45) {
  // At rest, (45) reads K_m (theta_d - theta) = -f: a commanded point 1 cm below where the robot rests on
  // the surface gives f = K_m * 0.01 > 0 pushing up, and the model is at its equilibrium:
  // e = G_m e + H_m f.
  const ReferenceModelConfig config;
  const ReferenceModel model = ReferenceModel::make(config, kDelta);
  Vec6 e = Vec6::Zero();
  e[0] = -0.01;  // z_d - z
  const Vec3 f(config.stiffness_Km[0] * 0.01, 0, 0);
  EXPECT_LT((model.G_m * e + model.H_m * f - e).norm(), 1e-15);
  EXPECT_GT((model.G_m * e - model.H_m * f - e).norm(), 1e-4) << "the opposite sign is not an equilibrium";
}

TEST(ReferenceModel, UnstableEulerModelIsRefusedWithTheJointNamed) {
  ReferenceModelConfig config;
  config.mass_Mm[1] = 0.5;  // Delta C / M = 8: Euler is unstable
  try {
    ReferenceModel::make(config, kDelta);
    FAIL() << "an unstable model was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not asymptotically stable"), std::string::npos) << e.what();
  }
  // The exact discretisation of the same (stable, continuous) model is accepted.
  config.discretisation = ReferenceModelConfig::Discretisation::kZeroOrderHold;
  EXPECT_LT(ReferenceModel::make(config, kDelta).spectral_radius(), 1.0);
}

TEST(ReferenceModel, DefaultIsAsymptoticallyStable) {
  EXPECT_LT(ReferenceModel::make(ReferenceModelConfig{}, kDelta).spectral_radius(), 1.0);
}

}  // namespace
}  // namespace mrlc
