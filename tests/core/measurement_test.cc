// Measurement models and seeded randomness: encoders and the differentiator (A6), the force-noise chain,
// the random streams, the trial-to-trial conditions (A4) and the dynamics fluctuation (A5).
//
// Statistical checks draw from fixed seeds, so they are deterministic; their tolerances are set at five
// standard errors of the estimated quantity, so a correct implementation would pass for almost any seed,
// while a wrong scale (a factor of 2 in a bound, sqrt(dt) left out, ...) is many tolerances away.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "mrlc/config.h"
#include "mrlc/disturbance.h"
#include "mrlc/measurement.h"
#include "mrlc/random.h"
#include "mrlc/types.h"

namespace {

using mrlc::ForceNoise;
using mrlc::ForceNoiseStage;
using mrlc::JointSensor;
using mrlc::MeasurementConfig;
using mrlc::Random;
using mrlc::Vec3;
using mrlc::Vec6;

constexpr double kPi = 3.14159265358979323846;
// Control period of the default task, Delta = 5 / 244 s.
constexpr double kDt = 5.0 / 244.0;

// A quantised value divided by its resolution is an integer up to the rounding of one multiplication and
// one division (a few 1e-16 relative at the counts reached here); 1e-9 of a count is far above that and
// far below any real offset (a count shifted by half a resolution is off by 0.5).
constexpr double kCountTolerance = 1e-9;
// Resolutions computed by the library and by the test from the same numbers differ by rounding only.
constexpr double kResolutionRelTolerance = 1e-14;

// Distance of x / step from the nearest integer.
double distance_from_multiple(double x, double step) {
  const double counts = x / step;
  return std::abs(counts - std::round(counts));
}

struct Moments {
  double mean = 0.0;
  double variance = 0.0;  // unbiased sample variance
  double max_abs = 0.0;
};

Moments moments(const std::vector<double>& samples) {
  Moments m;
  const double n = static_cast<double>(samples.size());
  for (double x : samples) m.mean += x;
  m.mean /= n;
  for (double x : samples) {
    m.variance += (x - m.mean) * (x - m.mean);
    m.max_abs = std::max(m.max_abs, std::abs(x));
  }
  m.variance /= n - 1.0;
  return m;
}

ForceNoiseStage uniform_stage(double bound) {
  ForceNoiseStage s;
  s.model = ForceNoiseStage::Model::kUniform;
  s.bound_N = bound;
  return s;
}
ForceNoiseStage gaussian_stage(double sigma) {
  ForceNoiseStage s;
  s.model = ForceNoiseStage::Model::kGaussian;
  s.sigma_N = sigma;
  return s;
}
ForceNoiseStage quantised_stage(double step) {
  ForceNoiseStage s;
  s.model = ForceNoiseStage::Model::kQuantised;
  s.step_N = step;
  return s;
}
ForceNoiseStage bias_drift_stage(double bias, double drift) {
  ForceNoiseStage s;
  s.model = ForceNoiseStage::Model::kBiasDrift;
  s.bias_N = bias;
  s.drift_N_per_sqrt_s = drift;
  return s;
}
ForceNoiseStage outlier_stage(double probability, double magnitude) {
  ForceNoiseStage s;
  s.model = ForceNoiseStage::Model::kOutlier;
  s.probability = probability;
  s.magnitude_N = magnitude;
  return s;
}

// A true force that changes from step to step, with f2, f3 zero as the surface gives.
Vec3 true_force(int j) { return Vec3(10.0 + 3.0 * std::sin(0.05 * j), 0.0, 0.0); }

// Random joint positions inside the default joint limits, negative z1 included.
std::vector<Vec3> sample_positions(int count) {
  Random random(20240611);
  std::vector<Vec3> positions;
  for (int n = 0; n < count; ++n)
    positions.emplace_back(-0.2 + 0.3 * random.uniform01(), 2.9 * random.uniform01(), 0.3 + 2.3 * random.uniform01());
  return positions;
}

Vec6 state_of(const Vec3& theta, const Vec3& theta_dot) { return mrlc::stack(theta, theta_dot); }

MeasurementConfig quantised_config() {
  MeasurementConfig c;
  c.encoder_quantisation = true;
  return c;
}

// ---------------------------------------------------------------------------------------------------------
// Encoders.

TEST(MeasurementEncoder, ResolutionFromDefaultConfig) {
  const JointSensor sensor(quantised_config(), kDt);
  const Vec3& r = sensor.resolution();
  EXPECT_EQ(r[0], 1.044e-5);  // joint 1: given at the joint, used as is
  // 600 and 800 lines, x4 quadrature, gear 50: 2 pi / 120000 and 2 pi / 160000 rad a count.
  EXPECT_NEAR(r[1], 2.0 * kPi / 120000.0, kResolutionRelTolerance * r[1]);
  EXPECT_NEAR(r[2], 2.0 * kPi / 160000.0, kResolutionRelTolerance * r[2]);
}

TEST(MeasurementEncoder, ResolutionFollowsConfigValues) {
  MeasurementConfig c = quantised_config();
  c.joint1_m_per_pulse = 2.5e-6;
  c.pulses_per_rev = Vec3(0, 1000, 250);
  c.quadrature = 2.0;
  c.gear_ratio = Vec3(1, 10, 80);
  const JointSensor sensor(c, kDt);
  const Vec3& r = sensor.resolution();
  EXPECT_EQ(r[0], 2.5e-6);
  const double expected2 = 2.0 * kPi / (1000.0 * 2.0 * 10.0);
  const double expected3 = 2.0 * kPi / (250.0 * 2.0 * 80.0);
  EXPECT_NEAR(r[1], expected2, kResolutionRelTolerance * expected2);
  EXPECT_NEAR(r[2], expected3, kResolutionRelTolerance * expected3);
}

TEST(MeasurementEncoder, ResolutionIsZeroWithoutQuantisation) {
  const JointSensor sensor(MeasurementConfig{}, kDt);
  EXPECT_TRUE(sensor.resolution().isZero());
}

TEST(MeasurementEncoder, QuantisedPositionsAreWholeCountsWithinHalfACount) {
  JointSensor sensor(quantised_config(), kDt);
  const Vec3 r = sensor.resolution();
  ASSERT_TRUE((r.array() > 0.0).all());
  int off_grid_truths = 0;
  for (const Vec3& theta : sample_positions(5000)) {
    const Vec3 measured = sensor.measure(state_of(theta, Vec3(0.1, -0.2, 0.3))).position;
    for (int i = 0; i < mrlc::kJoints; ++i) {
      EXPECT_LE(distance_from_multiple(measured[i], r[i]), kCountTolerance) << "joint " << i + 1;
      // Nearest count: never more than half a count away (plus the rounding of the product).
      EXPECT_LE(std::abs(measured[i] - theta[i]), 0.5 * r[i] * (1.0 + kCountTolerance)) << "joint " << i + 1;
      if (measured[i] != theta[i]) ++off_grid_truths;
    }
  }
  // The truths are not on the grid, so quantisation must actually change them.
  EXPECT_GT(off_grid_truths, 3 * 5000 - 10);
}

TEST(MeasurementEncoder, QuantisationRoundsToTheNearestCount) {
  JointSensor sensor(quantised_config(), kDt);
  const Vec3 r = sensor.resolution();
  // 7.3 and -7.3 counts, 12.6 counts: nearest are 7, -7 and 13 (truncation would give 12, floor -8).
  const Vec3 theta(7.3 * r[0], -7.3 * r[1], 12.6 * r[2]);
  const Vec3 measured = sensor.measure(state_of(theta, Vec3::Zero())).position;
  EXPECT_NEAR(measured[0] / r[0], 7.0, kCountTolerance);
  EXPECT_NEAR(measured[1] / r[1], -7.0, kCountTolerance);
  EXPECT_NEAR(measured[2] / r[2], 13.0, kCountTolerance);
}

TEST(MeasurementEncoder, WithoutQuantisationPositionIsExact) {
  JointSensor sensor(MeasurementConfig{}, kDt);
  for (const Vec3& theta : sample_positions(100)) {
    const Vec3 measured = sensor.measure(state_of(theta, Vec3(1, 2, 3))).position;
    EXPECT_EQ(measured, theta);
  }
}

// ---------------------------------------------------------------------------------------------------------
// Velocity: exact, or the paper's backward difference of measured positions.

TEST(MeasurementVelocity, ExactModeReturnsTrueVelocity) {
  MeasurementConfig c = quantised_config();
  c.velocity = MeasurementConfig::Velocity::kTrue;
  JointSensor sensor(c, kDt);
  Random random(7);
  for (int j = 0; j < 200; ++j) {
    const Vec3 theta_dot(random.symmetric(), 3.0 * random.symmetric(), 5.0 * random.symmetric());
    const Vec3 theta(0.01 * j, 1.0 + 0.001 * j, 1.5 - 0.002 * j);
    const mrlc::JointMeasurement m = sensor.measure(state_of(theta, theta_dot));
    EXPECT_EQ(m.velocity, theta_dot) << "step " << j;  // the first step too: no differentiator here
  }
}

void check_backward_difference(const MeasurementConfig& c) {
  JointSensor sensor(c, kDt);
  std::vector<Vec3> positions;
  for (int j = 0; j < 50; ++j)
    positions.emplace_back(-0.01 * std::sin(0.1 * j), 2.0 + 0.03 * j, 1.9 - 0.02 * j + 0.001 * j * j);
  for (int pass = 0; pass < 2; ++pass) {  // a second trial after reset() starts over
    sensor.reset();
    Vec3 previous = Vec3::Zero();
    for (std::size_t j = 0; j < positions.size(); ++j) {
      // The true velocity is deliberately unrelated to the positions: the estimate must not read it.
      const mrlc::JointMeasurement m = sensor.measure(state_of(positions[j], Vec3(9, 9, 9)));
      if (j == 0) {
        EXPECT_TRUE(m.velocity.isZero()) << "first sample of pass " << pass << ": " << m.velocity.transpose();
      } else {
        const Vec3 expected = (m.position - previous) / kDt;
        EXPECT_EQ(m.velocity, expected) << "step " << j << " of pass " << pass;
        EXPECT_NE(m.velocity, Vec3::Zero());
      }
      previous = m.position;
    }
  }
}

TEST(MeasurementVelocity, BackwardDifferenceOfQuantisedPositions) {
  MeasurementConfig c = quantised_config();
  c.velocity = MeasurementConfig::Velocity::kBackwardDifference;
  check_backward_difference(c);
}

TEST(MeasurementVelocity, BackwardDifferenceOfExactPositions) {
  MeasurementConfig c;
  c.velocity = MeasurementConfig::Velocity::kBackwardDifference;
  check_backward_difference(c);
}

TEST(MeasurementVelocity, StateStacksPositionAndVelocity) {
  JointSensor sensor(MeasurementConfig{}, kDt);
  const Vec6 x = state_of(Vec3(0.01, 2.0, 1.5), Vec3(-0.1, 0.2, 0.3));
  EXPECT_EQ(sensor.measure(x).state(), x);
}

// ---------------------------------------------------------------------------------------------------------
// Force noise.

// Noise n(j) = f_hat(j) - f(j) per component, over `steps` steps of one trial.
std::vector<std::vector<double>> noise_per_component(ForceNoise& noise, int steps, bool zero_force = false) {
  std::vector<std::vector<double>> out(mrlc::kJoints);
  for (int j = 0; j < steps; ++j) {
    const Vec3 f = zero_force ? Vec3::Zero() : true_force(j);
    const Vec3 n = noise.apply(f) - f;
    for (int i = 0; i < mrlc::kJoints; ++i) out[static_cast<std::size_t>(i)].push_back(n[i]);
  }
  return out;
}

constexpr int kNoiseSamples = 100000;  // per component
// Uniform on [-B, B]: Var(x^2) = B^4/5 - B^4/9 = 4 B^4 / 45, so the sample variance has a relative
// standard error of sqrt(4/45) / (1/3) / sqrt(n) = 0.28 % at n = 1e5; five of them: 1.5 %.
constexpr double kUniformVarianceRelTolerance = 0.015;
// The mean of n uniform samples has standard error B / sqrt(3 n) = 0.0018 B; five of them: 0.01 B.
constexpr double kUniformMeanTolerance = 0.01;  // of B
// A gaussian sample standard deviation has relative standard error 1 / sqrt(2 n) = 0.22 %; five: 1.2 %.
constexpr double kGaussianStdRelTolerance = 0.012;
// The mean of n gaussian samples has standard error sigma / sqrt(n) = 0.0032 sigma; five: 0.016 sigma.
constexpr double kGaussianMeanTolerance = 0.016;  // of sigma

TEST(ForceNoise, EmptyChainIsIdentity) {
  ForceNoise noise({}, kDt);
  EXPECT_TRUE(noise.empty());
  noise.reset(1, 0);
  for (int j = 0; j < 100; ++j) {
    const Vec3 f(true_force(j)[0], -0.25 * j, 1e-300);
    EXPECT_EQ(noise.apply(f), f);
  }
}

TEST(ForceNoise, UniformStageIsBoundedWithVarianceBoundSquaredOverThree) {
  constexpr double kBound = 2.5;
  ForceNoise noise({uniform_stage(kBound)}, kDt);
  EXPECT_FALSE(noise.empty());
  noise.reset(11, 3);
  const auto samples = noise_per_component(noise, kNoiseSamples);
  for (int i = 0; i < mrlc::kJoints; ++i) {
    const Moments m = moments(samples[static_cast<std::size_t>(i)]);
    EXPECT_LE(m.max_abs, kBound) << "component " << i + 1;
    // The whole interval is used, not half of it (1e5 draws reach within 1e-4 B of the ends).
    EXPECT_GT(m.max_abs, 0.999 * kBound) << "component " << i + 1;
    EXPECT_NEAR(m.variance, kBound * kBound / 3.0, kUniformVarianceRelTolerance * kBound * kBound / 3.0)
        << "component " << i + 1;
    EXPECT_NEAR(m.mean, 0.0, kUniformMeanTolerance * kBound) << "component " << i + 1;
  }
}

TEST(ForceNoise, GaussianStageHasGivenStandardDeviationAndZeroMean) {
  constexpr double kSigma = 0.4;
  ForceNoise noise({gaussian_stage(kSigma)}, kDt);
  noise.reset(12, 0);
  const auto samples = noise_per_component(noise, kNoiseSamples);
  for (int i = 0; i < mrlc::kJoints; ++i) {
    const Moments m = moments(samples[static_cast<std::size_t>(i)]);
    EXPECT_NEAR(std::sqrt(m.variance), kSigma, kGaussianStdRelTolerance * kSigma) << "component " << i + 1;
    EXPECT_NEAR(m.mean, 0.0, kGaussianMeanTolerance * kSigma) << "component " << i + 1;
    // Gaussian, not bounded: 1e5 draws exceed 4 sigma (p = 6.3e-5 each) several times.
    EXPECT_GT(m.max_abs, 4.0 * kSigma) << "component " << i + 1;
  }
}

TEST(ForceNoise, EveryComponentGetsNoise) {
  // f2 and f3 are zero in truth; the sensor still adds noise to them.
  ForceNoise noise({uniform_stage(1.0)}, kDt);
  noise.reset(1, 0);
  int nonzero[mrlc::kJoints] = {0, 0, 0};
  for (int j = 0; j < 1000; ++j) {
    const Vec3 n = noise.apply(true_force(j)) - true_force(j);
    for (int i = 0; i < mrlc::kJoints; ++i)
      if (n[i] != 0.0) ++nonzero[i];
  }
  for (int i = 0; i < mrlc::kJoints; ++i) EXPECT_EQ(nonzero[i], 1000) << "component " << i + 1;
}

TEST(ForceNoise, ComponentsAreNotCopiesOfEachOther) {
  ForceNoise noise({gaussian_stage(1.0)}, kDt);
  noise.reset(5, 5);
  int equal = 0;
  for (int j = 0; j < 1000; ++j) {
    const Vec3 n = noise.apply(Vec3::Zero());
    if (n[0] == n[1] || n[1] == n[2] || n[0] == n[2]) ++equal;
  }
  EXPECT_EQ(equal, 0);
}

TEST(ForceNoise, QuantisedStageGivesMultiplesOfTheStepNearTheInput) {
  constexpr double kStep = 0.05;
  ForceNoise noise({quantised_stage(kStep)}, kDt);
  noise.reset(1, 0);
  Random random(3);
  for (int j = 0; j < 10000; ++j) {
    const Vec3 f(50.0 * random.symmetric(), 2.0 * random.symmetric(), 0.3 * random.symmetric());
    const Vec3 q = noise.apply(f);
    for (int i = 0; i < mrlc::kJoints; ++i) {
      EXPECT_LE(distance_from_multiple(q[i], kStep), kCountTolerance) << q[i];
      EXPECT_LE(std::abs(q[i] - f[i]), 0.5 * kStep * (1.0 + kCountTolerance));
    }
  }
}

TEST(ForceNoise, ChainOrderMatters) {
  constexpr double kStep = 0.25;
  ForceNoise uniform_then_quantised({uniform_stage(1.0), quantised_stage(kStep)}, kDt);
  ForceNoise quantised_then_uniform({quantised_stage(kStep), uniform_stage(1.0)}, kDt);
  uniform_then_quantised.reset(2, 1);
  quantised_then_uniform.reset(2, 1);
  int off_grid_last_uniform = 0;
  constexpr int kSteps = 2000;
  for (int j = 0; j < kSteps; ++j) {
    const Vec3 a = uniform_then_quantised.apply(true_force(j));
    const Vec3 b = quantised_then_uniform.apply(true_force(j));
    for (int i = 0; i < mrlc::kJoints; ++i) {
      EXPECT_LE(distance_from_multiple(a[i], kStep), kCountTolerance) << "step " << j << " component " << i + 1;
      if (distance_from_multiple(b[i], kStep) > kCountTolerance) ++off_grid_last_uniform;
    }
  }
  // With the uniform stage last, the output is continuous: (practically) never on the grid.
  EXPECT_GT(off_grid_last_uniform, 3 * kSteps - 5);
}

TEST(ForceNoise, BiasDriftFirstSampleCarriesTheInitialBias) {
  constexpr double kBias = 0.75;
  ForceNoise noise({bias_drift_stage(kBias, 2.0)}, kDt);
  for (int k = 0; k < 20; ++k) {
    noise.reset(9, k);
    EXPECT_EQ(noise.apply(Vec3::Zero()), Vec3::Constant(kBias)) << "trial " << k;
    // After the first sample the bias has moved (a random walk, not a constant).
    const Vec3 second = noise.apply(Vec3::Zero());
    EXPECT_TRUE((second.array() != kBias).all()) << "trial " << k;
  }
  // With a nonzero force: f + bias, f2 and f3 included.
  noise.reset(9, 0);
  const Vec3 f = true_force(0);
  EXPECT_EQ(noise.apply(f), Vec3(f[0] + kBias, kBias, kBias));
}

TEST(ForceNoise, BiasDriftWithoutDriftIsConstant) {
  constexpr double kBias = -1.25;
  ForceNoise noise({bias_drift_stage(kBias, 0.0)}, kDt);
  noise.reset(9, 0);
  for (int j = 0; j < 100; ++j) EXPECT_EQ(noise.apply(Vec3::Zero()), Vec3::Constant(kBias));
}

TEST(ForceNoise, BiasDriftVarianceGrowsLikeDriftSquaredTimesElapsedTime) {
  // The bias is a random walk b(j+1) = b(j) + D sqrt(Delta) xi(j): after n steps its variance across trials
  // is D^2 n Delta. Each trial restarts it at bias_N from a stream of its own.
  constexpr double kBias = 0.5;
  constexpr double kDrift = 3.0;  // N / sqrt(s)
  constexpr int kTrials = 20000;
  constexpr int kShortSteps = 25, kLongSteps = 100;
  // 3 components x 20000 trials = 6e4 independent gaussian samples: the sample variance has relative
  // standard error sqrt(2 / 6e4) = 0.58 %; five of them: 2.9 %.
  constexpr double kVarianceRelTolerance = 0.03;
  ForceNoise noise({bias_drift_stage(kBias, kDrift)}, kDt);
  std::vector<double> after_short, after_long;
  for (int k = 0; k < kTrials; ++k) {
    noise.reset(77, k);
    for (int j = 0; j <= kLongSteps; ++j) {
      const Vec3 n = noise.apply(Vec3::Zero());  // sample j carries the bias after j updates
      if (j == kShortSteps || j == kLongSteps)
        for (int i = 0; i < mrlc::kJoints; ++i) (j == kShortSteps ? after_short : after_long).push_back(n[i]);
    }
  }
  for (const auto& [steps, samples] : {std::pair{kShortSteps, &after_short}, std::pair{kLongSteps, &after_long}}) {
    const Moments m = moments(*samples);
    const double expected = kDrift * kDrift * steps * kDt;
    EXPECT_NEAR(m.variance, expected, kVarianceRelTolerance * expected) << "after " << steps << " steps";
    // The walk has no drift of its own: the mean stays at the initial bias (five standard errors).
    EXPECT_NEAR(m.mean, kBias, 5.0 * std::sqrt(expected / static_cast<double>(samples->size())))
        << "after " << steps << " steps";
  }
}

TEST(ForceNoise, OutlierRateAndSize) {
  constexpr double kProbability = 0.02;
  constexpr double kMagnitude = 7.5;
  // n = 3e5 Bernoulli(p) samples: the observed rate has standard error sqrt(p (1 - p) / n) = 2.6e-4;
  // five of them: 1.3e-3.
  constexpr double kRateTolerance = 1.3e-3;
  // About 6000 outliers: the fraction with a positive sign has standard error 0.5 / sqrt(6000) = 0.0065;
  // five of them: 0.033.
  constexpr double kSignFractionTolerance = 0.033;
  ForceNoise noise({outlier_stage(kProbability, kMagnitude)}, kDt);
  noise.reset(4, 2);
  const auto samples = noise_per_component(noise, kNoiseSamples, /*zero_force=*/true);
  int outliers = 0, positive = 0, total = 0;
  for (const auto& component : samples) {
    for (double n : component) {
      ++total;
      if (n == 0.0) continue;
      ++outliers;
      EXPECT_EQ(std::abs(n), kMagnitude);
      if (n > 0.0) ++positive;
    }
  }
  const double rate = static_cast<double>(outliers) / total;
  EXPECT_NEAR(rate, kProbability, kRateTolerance);
  ASSERT_GT(outliers, 0);
  EXPECT_NEAR(static_cast<double>(positive) / outliers, 0.5, kSignFractionTolerance);
}

TEST(ForceNoise, OutlierProbabilityZeroAndOne) {
  ForceNoise never({outlier_stage(0.0, 5.0)}, kDt);
  ForceNoise always({outlier_stage(1.0, 5.0)}, kDt);
  never.reset(1, 0);
  always.reset(1, 0);
  for (int j = 0; j < 1000; ++j) {
    const Vec3 f = true_force(j);
    EXPECT_EQ(never.apply(f), f);
    const Vec3 n = always.apply(Vec3::Zero());
    EXPECT_EQ(n.cwiseAbs(), Vec3::Constant(5.0));
  }
}

// ---------------------------------------------------------------------------------------------------------
// Determinism of the seeded streams.

std::vector<ForceNoiseStage> full_chain() {
  return {gaussian_stage(0.3), uniform_stage(0.2), bias_drift_stage(0.1, 1.0), outlier_stage(0.05, 4.0),
          quantised_stage(0.01)};
}

std::vector<Vec3> noise_sequence(std::uint64_t seed, int trial, int steps = 500) {
  ForceNoise noise(full_chain(), kDt);
  noise.reset(seed, trial);
  std::vector<Vec3> out;
  for (int j = 0; j < steps; ++j) out.push_back(noise.apply(true_force(j)));
  return out;
}

int count_differences(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  int differ = 0;
  for (std::size_t j = 0; j < a.size(); ++j)
    if (a[j] != b[j]) ++differ;
  return differ;
}

TEST(NoiseDeterminism, SameSeedAndTrialGiveIdenticalForceNoise) {
  const auto a = noise_sequence(42, 7);
  const auto b = noise_sequence(42, 7);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t j = 0; j < a.size(); ++j) EXPECT_EQ(a[j], b[j]) << "step " << j;  // bit for bit
}

TEST(NoiseDeterminism, ResetReplaysTheSameTrial) {
  ForceNoise noise(full_chain(), kDt);
  std::vector<Vec3> first, second;
  noise.reset(42, 7);
  for (int j = 0; j < 300; ++j) first.push_back(noise.apply(true_force(j)));
  noise.reset(42, 8);  // another trial in between
  for (int j = 0; j < 100; ++j) noise.apply(true_force(j));
  noise.reset(42, 7);
  for (int j = 0; j < 300; ++j) second.push_back(noise.apply(true_force(j)));
  EXPECT_EQ(count_differences(first, second), 0);
}

TEST(NoiseDeterminism, DifferentTrialOrSeedGivesDifferentForceNoise) {
  const auto base = noise_sequence(42, 7);
  // Every step carries continuous gaussian and uniform noise: a different stream differs (almost) everywhere.
  EXPECT_GT(count_differences(base, noise_sequence(42, 8)), 490);
  EXPECT_GT(count_differences(base, noise_sequence(43, 7)), 490);
  EXPECT_GT(count_differences(base, noise_sequence(42, 0)), 490);
}

TEST(NoiseDeterminism, EachStageHasItsOwnStream) {
  // Appending a stage that adds exactly zero (sigma 0) must not change what the first stage draws: it
  // draws from its own stream, not from one shared with later stages.
  ForceNoise alone({uniform_stage(1.0)}, kDt);
  ForceNoise followed({uniform_stage(1.0), gaussian_stage(0.0)}, kDt);
  alone.reset(3, 4);
  followed.reset(3, 4);
  for (int j = 0; j < 500; ++j) EXPECT_EQ(alone.apply(true_force(j)), followed.apply(true_force(j))) << j;
}

TEST(NoiseDeterminism, StagesAreIndependent) {
  // Two gaussian stages of sigma s add independent noise: variance 2 s^2. Stages that shared one sequence
  // would add the same draw twice: variance 4 s^2.
  constexpr double kSigma = 0.5;
  ForceNoise noise({gaussian_stage(kSigma), gaussian_stage(kSigma)}, kDt);
  noise.reset(6, 1);
  const auto samples = noise_per_component(noise, kNoiseSamples);
  for (int i = 0; i < mrlc::kJoints; ++i) {
    const Moments m = moments(samples[static_cast<std::size_t>(i)]);
    EXPECT_NEAR(std::sqrt(m.variance), std::sqrt(2.0) * kSigma, kGaussianStdRelTolerance * std::sqrt(2.0) * kSigma)
        << "component " << i + 1;
  }
}

TEST(NoiseRandom, SameSeedGivesIdenticalSequence) {
  Random a(123), b(123);
  for (int n = 0; n < 1000; ++n) {
    ASSERT_EQ(a.next(), b.next());
    ASSERT_EQ(a.uniform01(), b.uniform01());
    ASSERT_EQ(a.normal(), b.normal());
  }
}

TEST(NoiseRandom, DifferentSeedsDiffer) {
  Random a(123), b(124);
  int equal = 0;
  for (int n = 0; n < 1000; ++n)
    if (a.next() == b.next()) ++equal;
  EXPECT_EQ(equal, 0);
}

TEST(NoiseRandom, ForTrialSeparatesSeedsTrialsStreamsAndSubstreams) {
  using mrlc::Stream;
  const std::uint64_t reference = Random::for_trial(1, Stream::kForceNoise, 0, 0).next();
  EXPECT_EQ(Random::for_trial(1, Stream::kForceNoise, 0, 0).next(), reference);
  EXPECT_NE(Random::for_trial(2, Stream::kForceNoise, 0, 0).next(), reference);
  EXPECT_NE(Random::for_trial(1, Stream::kForceNoise, 1, 0).next(), reference);
  EXPECT_NE(Random::for_trial(1, Stream::kForceNoise, 0, 1).next(), reference);
  EXPECT_NE(Random::for_trial(1, Stream::kFluctuation, 0, 0).next(), reference);
  // Distinct first draws over many (stream, trial) pairs: no two of them share a stream.
  std::vector<std::uint64_t> first;
  for (Stream s : {Stream::kSurfaceHeight, Stream::kInitialState, Stream::kFluctuation, Stream::kForceNoise})
    for (std::uint64_t trial = 0; trial < 200; ++trial) first.push_back(Random::for_trial(1, s, trial).next());
  std::sort(first.begin(), first.end());
  EXPECT_EQ(std::adjacent_find(first.begin(), first.end()), first.end());
}

TEST(NoiseRandom, Uniform01IsInUnitIntervalFromTheTop53Bits) {
  Random a(99), b(99);
  double sum = 0.0, lowest = 1.0, highest = 0.0;
  constexpr int kDraws = 1000000;
  for (int n = 0; n < kDraws; ++n) {
    const double u = a.uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    // The documented construction: 53 random bits scaled by 2^-53, so exactly representable.
    ASSERT_EQ(u, static_cast<double>(b.next() >> 11) * 0x1.0p-53);
    sum += u;
    lowest = std::min(lowest, u);
    highest = std::max(highest, u);
  }
  // Mean of 1e6 uniforms: standard error 1 / sqrt(12e6) = 2.9e-4; five of them: 1.5e-3.
  constexpr double kMeanTolerance = 1.5e-3;
  EXPECT_NEAR(sum / kDraws, 0.5, kMeanTolerance);
  EXPECT_LT(lowest, 1e-5);
  EXPECT_GT(highest, 1.0 - 1e-5);
}

TEST(NoiseRandom, Uniform01MapsExtremeBitPatterns) {
  // The largest 53-bit value maps just below 1, never to 1.
  EXPECT_LT(static_cast<double>(~std::uint64_t{0} >> 11) * 0x1.0p-53, 1.0);
  Random r(5);
  for (int n = 0; n < 1000; ++n) {
    const double s = r.symmetric();
    ASSERT_GE(s, -1.0);
    ASSERT_LT(s, 1.0);
  }
}

TEST(NoiseRandom, NormalUsesBothValuesOfABoxMullerPair) {
  // Two normals consume exactly one pair of uniforms: the second is the spare of the first.
  Random normals(2024), uniforms(2024);
  for (int pair = 0; pair < 1000; ++pair) {
    const double z1 = normals.normal();
    const double z2 = normals.normal();
    const double u1 = 1.0 - uniforms.uniform01();
    const double u2 = uniforms.uniform01();
    // Box-Muller: z1^2 + z2^2 = -2 ln u1, and the pair's angle is 2 pi u2.
    // Both are one sqrt/log/trig and a few products from the same uniforms: 1e-12 relative is ample.
    constexpr double kBoxMullerRelTolerance = 1e-12;
    const double radius2 = -2.0 * std::log(u1);
    ASSERT_NEAR(z1 * z1 + z2 * z2, radius2, kBoxMullerRelTolerance * radius2 + 1e-300) << "pair " << pair;
    ASSERT_NEAR(std::cos(2.0 * kPi * u2) * std::sqrt(radius2), z1, kBoxMullerRelTolerance * std::sqrt(radius2));
    ASSERT_NEAR(std::sin(2.0 * kPi * u2) * std::sqrt(radius2), z2, kBoxMullerRelTolerance * std::sqrt(radius2));
  }
  // Afterwards both generators are at the same point of the underlying stream.
  EXPECT_EQ(normals.next(), uniforms.next());
}

TEST(NoiseRandom, ReseedDiscardsTheSpareNormal) {
  Random fresh(31);
  const double first = fresh.normal();
  Random reused(8);
  reused.normal();  // leaves a spare
  reused.reseed(31);
  EXPECT_EQ(reused.normal(), first);
}

TEST(NoiseRandom, NormalMomentsAreStandard) {
  Random r(555);
  std::vector<double> samples;
  for (int n = 0; n < kNoiseSamples; ++n) samples.push_back(r.normal());
  const Moments m = moments(samples);
  EXPECT_NEAR(m.mean, 0.0, kGaussianMeanTolerance);
  EXPECT_NEAR(std::sqrt(m.variance), 1.0, kGaussianStdRelTolerance);
}

// ---------------------------------------------------------------------------------------------------------
// Trial conditions (A4) and the dynamics fluctuation (A5).

// x0 + delta - x0 can differ from delta by rounding at the magnitude of x0 (about 2 rad here: 4.4e-16).
constexpr double kRoundingSlack = 1e-14;

Vec6 nominal_x0() { return state_of(Vec3(0.0, 2.017, 1.885), Vec3::Zero()); }

TEST(NoiseTrialConditions, ZeroBoundsGiveTheNominalStateAndHeight) {
  mrlc::Config config;  // no disturbance by default
  config.surface.height_m = -0.0275;
  const Vec6 x0 = state_of(Vec3(0.01, 2.0, 1.5), Vec3(0.1, -0.2, 0.3));
  for (int k = 0; k < 50; ++k) {
    const mrlc::TrialConditions c = mrlc::draw_trial_conditions(config, x0, k);
    EXPECT_EQ(c.initial_state, x0) << "trial " << k;
    EXPECT_EQ(c.surface_height, -0.0275) << "trial " << k;
  }
}

mrlc::Config disturbed_config() {
  mrlc::Config config;
  config.disturbance.initial_position_error = Vec3(1e-3, 0.01, 0.02);
  config.disturbance.initial_velocity_error = Vec3(2e-3, 0.03, 0.04);
  config.surface.height_m = -0.03;
  config.surface.height_variation_m = 0.005;
  config.experiment.seed = 17;
  return config;
}

TEST(NoiseTrialConditions, DrawsStayWithinBoundsAndUseThem) {
  const mrlc::Config config = disturbed_config();
  const Vec6 x0 = nominal_x0();
  Vec6 bound;
  bound << config.disturbance.initial_position_error, config.disturbance.initial_velocity_error;
  Vec6 largest = Vec6::Zero();
  double largest_height_offset = 0.0;
  constexpr int kTrials = 2000;
  for (int k = 0; k < kTrials; ++k) {
    const mrlc::TrialConditions c = mrlc::draw_trial_conditions(config, x0, k);
    const Vec6 sigma = c.initial_state - x0;
    for (int i = 0; i < mrlc::kState; ++i) {
      EXPECT_LE(std::abs(sigma[i]), bound[i] + kRoundingSlack) << "trial " << k << " component " << i;
      largest[i] = std::max(largest[i], std::abs(sigma[i]));
    }
    const double offset = c.surface_height - config.surface.height_m;
    EXPECT_LE(std::abs(offset), config.surface.height_variation_m + kRoundingSlack) << "trial " << k;
    largest_height_offset = std::max(largest_height_offset, std::abs(offset));
  }
  // 2000 uniform draws come within 5 % of the bound with probability 1 - 0.95^2000 (certain): the bounds
  // are used in full, each by its own component.
  for (int i = 0; i < mrlc::kState; ++i) EXPECT_GT(largest[i], 0.95 * bound[i]) << "component " << i;
  EXPECT_GT(largest_height_offset, 0.95 * config.surface.height_variation_m);
}

TEST(NoiseTrialConditions, SameSeedAndTrialIdenticalOtherwiseDifferent) {
  const mrlc::Config config = disturbed_config();
  const Vec6 x0 = nominal_x0();
  const mrlc::TrialConditions a = mrlc::draw_trial_conditions(config, x0, 5);
  const mrlc::TrialConditions b = mrlc::draw_trial_conditions(config, x0, 5);
  EXPECT_EQ(a.initial_state, b.initial_state);
  EXPECT_EQ(a.surface_height, b.surface_height);
  const mrlc::TrialConditions other_trial = mrlc::draw_trial_conditions(config, x0, 6);
  EXPECT_TRUE((other_trial.initial_state.array() != a.initial_state.array()).all());
  EXPECT_NE(other_trial.surface_height, a.surface_height);
  mrlc::Config reseeded = config;
  reseeded.experiment.seed = 18;
  const mrlc::TrialConditions other_seed = mrlc::draw_trial_conditions(reseeded, x0, 5);
  EXPECT_TRUE((other_seed.initial_state.array() != a.initial_state.array()).all());
  EXPECT_NE(other_seed.surface_height, a.surface_height);
}

TEST(NoiseTrialConditions, SurfaceHeightHasItsOwnStream) {
  // The height is drawn from its own stream: switching the initial-state error off does not move it.
  const mrlc::Config config = disturbed_config();
  mrlc::Config no_sigma = config;
  no_sigma.disturbance.initial_position_error.setZero();
  no_sigma.disturbance.initial_velocity_error.setZero();
  for (int k = 0; k < 20; ++k)
    EXPECT_EQ(mrlc::draw_trial_conditions(config, nominal_x0(), k).surface_height,
              mrlc::draw_trial_conditions(no_sigma, nominal_x0(), k).surface_height);
}

TEST(NoiseTrialConditions, SurfaceHeightComesFromTheSurfaceHeightStream) {
  // The stream ids are stable (recorded runs depend on them): x_s of trial k is the first draw of the
  // (seed, kSurfaceHeight, k) stream, so any component can reproduce it from that stream alone.
  const mrlc::Config config = disturbed_config();
  for (int k = 0; k < 20; ++k) {
    Random stream =
        Random::for_trial(config.experiment.seed, mrlc::Stream::kSurfaceHeight, static_cast<std::uint64_t>(k));
    const double expected = config.surface.height_m + config.surface.height_variation_m * stream.symmetric();
    EXPECT_EQ(mrlc::draw_trial_conditions(config, nominal_x0(), k).surface_height, expected) << "trial " << k;
  }
}

TEST(NoiseFluctuation, ZeroBoundGivesZeros) {
  mrlc::Fluctuation fluctuation(Vec3::Zero());
  fluctuation.reset(1, 0);
  for (int j = 0; j < 100; ++j) EXPECT_EQ(fluctuation.next(), Vec3::Zero());
}

TEST(NoiseFluctuation, StaysWithinBoundsPerJointAndUsesThem) {
  const Vec3 bound(2.0, 0.5, 0.125);
  mrlc::Fluctuation fluctuation(bound);
  fluctuation.reset(3, 1);
  Vec3 largest = Vec3::Zero();
  for (int j = 0; j < 10000; ++j) {
    const Vec3 d = fluctuation.next();
    for (int i = 0; i < mrlc::kJoints; ++i) {
      EXPECT_LE(std::abs(d[i]), bound[i]) << "step " << j << " joint " << i + 1;
      largest[i] = std::max(largest[i], std::abs(d[i]));
    }
  }
  for (int i = 0; i < mrlc::kJoints; ++i) EXPECT_GT(largest[i], 0.99 * bound[i]) << "joint " << i + 1;
}

TEST(NoiseFluctuation, PartlyZeroBoundGivesZeroOnThatJoint) {
  mrlc::Fluctuation fluctuation(Vec3(0.0, 1.0, 0.0));
  fluctuation.reset(3, 1);
  int moved = 0;
  for (int j = 0; j < 1000; ++j) {
    const Vec3 d = fluctuation.next();
    EXPECT_EQ(d[0], 0.0);
    EXPECT_EQ(d[2], 0.0);
    if (d[1] != 0.0) ++moved;
  }
  EXPECT_EQ(moved, 1000);
}

TEST(NoiseFluctuation, DrawsFromTheFluctuationStream) {
  // d_k(j) comes from the (seed, kFluctuation, k) stream, one draw per joint in order, not from a stream
  // another source (the force noise, the initial state) also uses.
  const Vec3 bound(1.0, 0.5, 0.25);
  mrlc::Fluctuation fluctuation(bound);
  fluctuation.reset(8, 2);
  Random stream = Random::for_trial(8, mrlc::Stream::kFluctuation, 2);
  for (int j = 0; j < 100; ++j) {
    const double d1 = bound[0] * stream.symmetric();
    const double d2 = bound[1] * stream.symmetric();
    const double d3 = bound[2] * stream.symmetric();
    EXPECT_EQ(fluctuation.next(), Vec3(d1, d2, d3)) << "step " << j;
  }
}

TEST(NoiseFluctuation, ReproducibleFromSeedAndTrial) {
  const Vec3 bound(1.0, 1.0, 1.0);
  mrlc::Fluctuation a(bound), b(bound), c(bound);
  a.reset(8, 2);
  b.reset(8, 2);
  c.reset(8, 3);
  int differ = 0;
  for (int j = 0; j < 500; ++j) {
    const Vec3 da = a.next();
    EXPECT_EQ(da, b.next()) << "step " << j;
    if (da != c.next()) ++differ;
  }
  EXPECT_EQ(differ, 500);
}

}  // namespace
