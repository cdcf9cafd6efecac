// What mrlc_launch will run: for each role, the resolved command and its full argv.
//
// argv = <host prefix> <command> <args...> then the common arguments, in this order:
//   --config F... --set k=v... [--set experiment.trials=K] --domain D --robot-id R --run-dir DIR
//   --log-level L --role NAME
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "deployment.h"

namespace mrlc::launch {

/// The arguments every role receives after its own.
struct CommonArguments {
  std::vector<std::string> configs;    ///< --config F, each, in order
  std::vector<std::string> overrides;  ///< --set k=v, each, in order
  std::optional<int> trials;           ///< adds --set experiment.trials=K after the overrides
  int domain = 0;
  int robot_id = 0;
  std::string run_directory;
  std::string log_level = "info";
};

/// The common arguments of one role, in the documented order.
std::vector<std::string> common_arguments(const CommonArguments& common, const std::string& role);

/// The words that run a command on host: empty for local. The one place where a remote host (ssh, or
/// `ip netns exec NAME`) would add its prefix.
std::vector<std::string> host_prefix(const std::string& host);

/// Throws DeploymentError (roles.<name>.host) for a host this launcher cannot reach yet.
void check_host(const Deployment& deployment, const RoleSpec& role);

struct RolePlan {
  std::string name;
  std::filesystem::path command;  ///< resolved, absolute
  std::vector<std::string> argv;  ///< what is executed; argv[0] is the program run
  std::string host;
  bool finishes_run = false;
  bool required = true;
};

/// Checks hosts, resolves commands and builds every role's argv, in deployment order.
std::vector<RolePlan> plan_roles(const Deployment& deployment, const SearchPaths& search, const CommonArguments& common);

}  // namespace mrlc::launch
