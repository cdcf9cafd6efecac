// mrlc_force_sensor: the force sensor with the noise chain of the configuration (force_noise:), the same
// models as the in-process runner, drawing the same seeded streams.
#include "force_sensor_node.h"
#include "mrlc/kernels/force_sensor_kernel.h"

int main(int argc, char** argv) {
  const auto options = mrlc::component::parse_command_line(
      argc, argv, "force_sensor", "MRLC force sensor: true contact force plus the configured noise chain.");
  const mrlc::LoadedConfig loaded = mrlc::component::load_configuration(options);
  return mrlc::ForceSensorNode<mrlc::ConfiguredForceNoise>::run(options, loaded.config,
                                                                mrlc::ConfiguredForceNoise(loaded.config));
}
