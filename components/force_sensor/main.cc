// mrlc_force_sensor: the force sensor with the noise chain of the configuration (force_noise:), the same
// models as the in-process runner, drawing the same seeded streams.
#include "force_sensor_node.h"
#include "mrlc/measurement.h"

namespace {

class ConfiguredNoise {
 public:
  explicit ConfiguredNoise(const mrlc::Config& config)
      : seed_(config.experiment.seed), chain_(config.force_noise, config.task.control_period_s()) {}
  void start_trial(int k) { chain_.reset(seed_, k); }
  mrlc::Vec3 measure(const mrlc::Vec3& f, int, int) { return chain_.apply(f); }

 private:
  std::uint64_t seed_;
  mrlc::ForceNoise chain_;
};

}  // namespace

int main(int argc, char** argv) {
  const auto options = mrlc::component::parse_command_line(
      argc, argv, "force_sensor", "MRLC force sensor: true contact force plus the configured noise chain.");
  const mrlc::LoadedConfig loaded = mrlc::component::load_configuration(options);
  return mrlc::ForceSensorNode<ConfiguredNoise>::run(options, loaded.config,
                                                                ConfiguredNoise(loaded.config));
}
