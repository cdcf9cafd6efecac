#include "mrlc/measurement.h"

#include <cmath>
#include <utility>

namespace mrlc {

JointSensor::JointSensor(const MeasurementConfig& config, double dt) : config_(config), dt_(dt) {
  if (config_.encoder_quantisation) {
    resolution_[0] = config_.joint1_m_per_pulse;
    for (int i = 1; i < kJoints; ++i)
      resolution_[i] = 2.0 * M_PI / (config_.pulses_per_rev[i] * config_.quadrature * config_.gear_ratio[i]);
  }
}

Vec3 JointSensor::quantise(const Vec3& theta) const {
  if (!config_.encoder_quantisation) return theta;
  Vec3 counted;
  for (int i = 0; i < kJoints; ++i) counted[i] = resolution_[i] * std::round(theta[i] / resolution_[i]);
  return counted;
}

JointMeasurement JointSensor::measure(const Vec6& x) {
  JointMeasurement m;
  m.position = quantise(position(x));
  if (config_.velocity == MeasurementConfig::Velocity::kTrue) {
    m.velocity = velocity(x);
  } else {
    m.velocity = first_ ? Vec3::Zero() : Vec3((m.position - previous_) / dt_);
  }
  previous_ = m.position;
  first_ = false;
  return m;
}

ForceNoise::ForceNoise(std::vector<ForceNoiseStage> stages, double dt)
    : stages_(std::move(stages)), streams_(stages_.size()), bias_(stages_.size(), Vec3::Zero()), dt_(dt) {}

void ForceNoise::reset(std::uint64_t seed, int trial) {
  for (std::size_t s = 0; s < stages_.size(); ++s) {
    streams_[s] = Random::for_trial(seed, Stream::kForceNoise, static_cast<std::uint64_t>(trial), s);
    bias_[s] = Vec3::Constant(stages_[s].bias_N);
  }
}

Vec3 ForceNoise::apply(const Vec3& force) {
  Vec3 f = force;
  for (std::size_t s = 0; s < stages_.size(); ++s) {
    const ForceNoiseStage& stage = stages_[s];
    Random& random = streams_[s];
    for (int i = 0; i < kJoints; ++i) {
      switch (stage.model) {
        case ForceNoiseStage::Model::kUniform:
          f[i] += stage.bound_N * random.symmetric();
          break;
        case ForceNoiseStage::Model::kGaussian:
          f[i] += stage.sigma_N * random.normal();
          break;
        case ForceNoiseStage::Model::kQuantised:
          f[i] = stage.step_N * std::round(f[i] / stage.step_N);
          break;
        case ForceNoiseStage::Model::kBiasDrift:
          f[i] += bias_[s][i];
          bias_[s][i] += stage.drift_N_per_sqrt_s * std::sqrt(dt_) * random.normal();
          break;
        case ForceNoiseStage::Model::kOutlier:
          if (random.uniform01() < stage.probability)
            f[i] += random.symmetric() < 0.0 ? -stage.magnitude_N : stage.magnitude_N;
          break;
      }
    }
  }
  return f;
}

}  // namespace mrlc
