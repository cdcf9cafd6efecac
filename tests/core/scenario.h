// Loads the project's own configuration files for tests: the default robot plus scenario overlays.
#pragma once

#include <string>
#include <vector>

#include "mrlc/config_loader.h"

namespace mrlc::testing {

inline Config load_scenario(const std::string& scenario, const std::vector<std::string>& overrides = {}) {
  std::vector<std::string> files = {std::string(MRLC_SOURCE_DIR) + "/config/seiko_tt3000.yaml"};
  if (!scenario.empty()) files.push_back(std::string(MRLC_SOURCE_DIR) + "/config/scenarios/" + scenario + ".yaml");
  return load_config(files, overrides).config;
}

/// The default robot, a scenario overlay, then a baseline overlay from config/baselines/.
inline Config load_baseline(const std::string& scenario, const std::string& baseline) {
  const std::string config = std::string(MRLC_SOURCE_DIR) + "/config/";
  return load_config({config + "seiko_tt3000.yaml", config + "scenarios/" + scenario + ".yaml",
                      config + "baselines/" + baseline + ".yaml"},
                     {})
      .config;
}

}  // namespace mrlc::testing
