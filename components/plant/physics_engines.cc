#include "physics_engines.h"

#include <stdexcept>

#include "mrlc/plant.h"

namespace mrlc {

std::unique_ptr<PhysicsEngine> make_physics_engine(const Config& config) {
  switch (config.plant.engine) {
    case PlantConfig::Engine::kAnalytic:
      return std::make_unique<Plant>(config.plant, config.surface, config.task.control_period_s());
    case PlantConfig::Engine::kMujoco:
      break;
  }
  throw std::runtime_error("plant.engine: mujoco is not built in yet");
}

std::string check_physics_engine(const Config& config) {
  try {
    (void)make_physics_engine(config);
    return {};
  } catch (const std::exception& e) {
    return e.what();
  }
}

std::string physics_engine_model(const Config&) { return {}; }

}  // namespace mrlc
