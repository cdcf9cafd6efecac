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

}  // namespace mrlc::testing
