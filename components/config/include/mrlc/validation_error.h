// The one error of every validated input file: the run configuration (config_loader.h, ConfigError) and the
// launcher's deployment (components/launcher/deployment.h, DeploymentError) are refused with it.
#pragma once

#include <stdexcept>
#include <string>

namespace mrlc {

/// A refused input: what() is "<source>: <key.path>: <reason>", or "<source>: <reason>" without a key; the
/// source is the file that gave the offending value ("--set" for an override).
class ValidationError : public std::runtime_error {
 public:
  ValidationError(std::string source, std::string key_path, std::string reason);
  const std::string& source() const { return source_; }
  const std::string& key_path() const { return key_path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string source_, key_path_, reason_;
};

}  // namespace mrlc
