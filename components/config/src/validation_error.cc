#include "mrlc/validation_error.h"

#include <utility>

namespace mrlc {

namespace {

std::string describe(const std::string& source, const std::string& key_path, const std::string& reason) {
  return key_path.empty() ? source + ": " + reason : source + ": " + key_path + ": " + reason;
}

}  // namespace

ValidationError::ValidationError(std::string source, std::string key_path, std::string reason)
    : std::runtime_error(describe(source, key_path, reason)),
      source_(std::move(source)),
      key_path_(std::move(key_path)),
      reason_(std::move(reason)) {}

}  // namespace mrlc
