// The deployment file of mrlc_launch: which roles to start, with which command, on which host.
//
//   roles:                                  # started in this order
//     logger: {command: mrlc_logger, args: [], host: local, finishes_run: true, required: true}
//     ...
//
// command is required; args (default []), host (default local), finishes_run (default false) and required
// (default true) are optional. Role names are [a-z_]+. Unknown keys, missing keys and wrong types are
// refused with a DeploymentError whose what() is "<file>: <key.path>: <reason>", like mrlc::ConfigError.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace mrlc::launch {

/// A deployment that was refused: "<source>: <key.path>: <reason>" (or "<source>: <reason>").
class DeploymentError : public std::runtime_error {
 public:
  DeploymentError(std::string source, std::string key_path, std::string reason);
  const std::string& source() const { return source_; }
  const std::string& key_path() const { return key_path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string source_, key_path_, reason_;
};

struct RoleSpec {
  std::string name;
  std::string command;             ///< as written in the file
  std::vector<std::string> args;   ///< the role's own arguments, before the common ones
  std::string host = "local";
  bool finishes_run = false;       ///< the run is complete when every such role has exited 0
  bool required = true;            ///< its death before the run is complete fails the run
};

struct Deployment {
  std::string file;                 ///< as given (used in messages)
  std::filesystem::path directory;  ///< absolute directory of the file: base of relative commands
  std::vector<RoleSpec> roles;      ///< in file order
};

/// Reads and validates a deployment file.
Deployment load_deployment(const std::string& file);
/// Validates deployment text; source names it in messages, directory is the base of relative commands.
Deployment parse_deployment(const std::string& text, const std::string& source, const std::filesystem::path& directory);

/// Where a command without '/' is looked for: the launcher's own directory first, then PATH.
struct SearchPaths {
  std::filesystem::path self_directory;
  std::string path_variable;  ///< the value of PATH, ':'-separated
  /// The directory of /proc/self/exe and the current PATH.
  static SearchPaths current();
};

/// The absolute path of a role's command: no '/' -> self_directory, then PATH; relative with '/' ->
/// relative to the deployment file's directory; absolute -> as is. Throws DeploymentError (key path
/// roles.<name>.command) naming the role and the command when it is missing or not executable.
std::filesystem::path resolve_command(const Deployment& deployment, const RoleSpec& role, const SearchPaths& search);

/// The first executable called name on path_variable, or an empty path.
std::filesystem::path find_on_path(const std::string& name, const std::string& path_variable);

}  // namespace mrlc::launch
