// The plant's physics engines, chosen by plant.engine: the one place that knows them all. The in-process
// runner and the plant role both take their engine from here, so that both run the same physics.
#pragma once

#include <memory>
#include <string>

#include "mrlc/config.h"
#include "mrlc/physics_engine.h"

namespace mrlc {

/// The engine plant.engine names, simulating config.plant and config.surface over the control period.
/// Throws std::runtime_error naming the key and the engine's own message when it cannot be built.
std::unique_ptr<PhysicsEngine> make_physics_engine(const Config& config);

/// "" when make_physics_engine(config) would succeed, else why (for a check before any process starts).
std::string check_physics_engine(const Config& config);

/// The engine's model as a file of its own, for the run directory: the MJCF of the MuJoCo engine
/// ("plant.xml", to reproduce the run or open it in MuJoCo's viewer); "" for the analytic engine.
std::string physics_engine_model(const Config& config);
/// That file's name in the run directory.
inline constexpr const char* kPhysicsEngineModelFile = "plant.xml";

}  // namespace mrlc
