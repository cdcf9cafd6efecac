#include "physics_engines.h"

#include <stdexcept>

#include "mrlc/mujoco/mjcf.h"
#include "mrlc/mujoco/mujoco_engine.h"
#include "mrlc/plant.h"

namespace mrlc {

namespace {

/// MuJoCo's refusals span lines ("Error: ...\nObject name = link3, ..."): one line for logs.
std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

/// "; from plant.link_mass_kg[3], ..." for the model element MuJoCo names, or "".
std::string keys_named_in(const std::string& message) {
  static const std::string kObject = "Object name = ";
  const auto at = message.find(kObject);
  if (at == std::string::npos) return {};
  const auto start = at + kObject.size();
  const std::string object = message.substr(start, message.find_first_of(", \n", start) - start);
  const char* keys = configuration_keys_of(object);
  return *keys != '\0' ? std::string("; '") + object + "' is made from " + keys : std::string();
}

}  // namespace

std::unique_ptr<PhysicsEngine> make_physics_engine(const Config& config) {
  const double dt = config.task.control_period_s();
  switch (config.plant.engine) {
    case PlantConfig::Engine::kAnalytic:
      return std::make_unique<Plant>(config.plant, config.surface, dt);
    case PlantConfig::Engine::kMujoco:
      try {
        // native contact linearised at the default task's rest force (mjcf.h: task_contact_force)
        return std::make_unique<MujocoEngine>(config.plant, config.surface, dt, config.plant.mujoco.contact,
                                              task_contact_force(config));
      } catch (const std::exception& e) {
        throw std::runtime_error(std::string("plant.engine: mujoco (plant.mujoco.contact: ") +
                                 to_string(config.plant.mujoco.contact) + "): " + one_line(e.what()) +
                                 keys_named_in(e.what()));
      }
  }
  throw std::logic_error("plant.engine: an engine without a maker");
}

std::string check_physics_engine(const Config& config) {
  try {
    (void)make_physics_engine(config);
    return {};
  } catch (const std::exception& e) {
    return e.what();
  }
}

std::string physics_engine_model(const Config& config) {
  if (config.plant.engine != PlantConfig::Engine::kMujoco) return {};
  return scara_mjcf(config.plant, config.surface, config.task.control_period_s(), config.plant.mujoco.contact,
                    task_contact_force(config));
}

}  // namespace mrlc
