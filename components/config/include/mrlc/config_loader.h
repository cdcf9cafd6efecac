// Loading and validating a layered YAML configuration into mrlc::Config.
//
// Layering: the files are merged in order, key by key (maps merge recursively; a scalar or a sequence in a
// later file replaces the earlier one). Then each "--set key.path=value" override replaces one value
// (the value is parsed as YAML, so "[1, 2, 3]" is a sequence). After merging, every key of Config must be
// present exactly once, with the right type, size and range; unknown keys are errors. Nothing is returned
// from a configuration that fails any check.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "mrlc/config.h"
#include "mrlc/validation_error.h"

namespace mrlc {

/// A configuration that was refused. what() is "<source>: <key.path>: <reason>", where <source> is the file
/// that gave the offending value (or "--set" for an override, or the file list for a missing key); a YAML
/// syntax error reads "<file>:<line>:<column>: YAML syntax error: <reason>", and so does a refused anchor,
/// alias or nesting ("<file>:<line>:<column>: YAML anchors (&a) and aliases are not allowed ...").
using ConfigError = ValidationError;

struct LoadedConfig {
  Config config;
  std::string effective_yaml;        ///< the merged configuration, all keys, as YAML (written into run dirs).
  std::vector<std::string> sources;  ///< the files and overrides, in the order applied.
};

/// Loads, merges and validates. Throws ConfigError on any problem (file missing, syntax, a YAML anchor or
/// alias, a document beyond the bounds of size, nodes and nesting, unknown key, missing key, wrong type,
/// wrong size, out of range, a start pose or reference outside the joint limits, friction or end stops the
/// plant's explicit integration cannot follow, unstable reference model). Every number has a bounded range
/// that keeps a run finite and bounded in time (config_loader.cc, the schema).
LoadedConfig load_config(const std::vector<std::string>& files, const std::vector<std::string>& overrides);

}  // namespace mrlc
