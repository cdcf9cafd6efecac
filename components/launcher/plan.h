// What mrlc_launch will run: for each role, the resolved command, its full argv and its environment.
//
// argv = <host prefix> <command> <args...> then the common arguments, in this order:
//   --config F... --set k=v... [--set experiment.trials=K] --domain D --robot-id R --run-dir DIR
//   --log-level L --role NAME [--pause-tolerance-s S]
//
// Hosts (deployment.h): local runs the command itself; netns:NAME runs `ip netns exec NAME <command...>`;
// an ssh destination runs `ssh -o BatchMode=yes -tt -- DEST "cd 'CWD' && exec env 'K=V'... '<command>' '<arg>'..."`
// (the remote command is one shell word list, every word single-quoted; CWD is the launcher's working directory, so
// relative paths mean the same there; -tt: a pseudo-terminal, so that the remote process gets SIGHUP when the
// connection ends, its stderr then arriving on stdout).
//
// Environment of every role (set by the launcher; for ssh through `env` on the remote side): the contract of
// mrlc/environment.h (components/common), which the DDS layer reads: the transport, the discovery server,
// the network, the keystore, and this launch's run token.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "deployment.h"

namespace mrlc::launch {

/// The arguments every role receives after its own.
struct CommonArguments {
  std::vector<std::string> configs;         ///< --config F, each, in order
  std::vector<std::string> overrides;       ///< --set k=v, each, in order
  std::optional<int> trials;                ///< adds --set experiment.trials=K after the overrides
  std::optional<double> pause_tolerance_s;  ///< --pause-tolerance-s S (the deployment's pause_tolerance_s)
  int domain = 0;
  int robot_id = 0;
  std::string run_directory;
  std::string log_level = "info";
  std::string working_directory;  ///< where ssh roles cd to first (the launcher's); empty: the remote home
  std::string run_token;          ///< MRLC_RUN_TOKEN of every role; empty: none
};

/// The common arguments of one role, in the documented order.
std::vector<std::string> common_arguments(const CommonArguments& common, const std::string& role);

/// The programs that reach other hosts, as they are executed (absolute paths, or names when not found).
struct HostPrograms {
  std::string ip = "ip";
  std::string ssh = "ssh";
  /// ip and ssh looked up on search.path_variable.
  static HostPrograms find(const SearchPaths& search);
};

/// One word for a POSIX shell: single-quoted unless made only of safe characters.
std::string shell_quote(const std::string& word);

/// The words before the command of a local or netns host: empty for local, {ip, netns, exec, NAME} for netns.
/// (ssh needs the whole command: host_command.)
std::vector<std::string> host_prefix(const std::string& host, const HostPrograms& programs = {});

/// The argv that runs command (argv[0] the program) on host with the given extra environment (K=V each):
/// for local and netns the environment is handed to the process by the launcher (RolePlan::environment), for ssh
/// it is part of the remote command.
std::vector<std::string> host_command(const std::string& host, const std::vector<std::string>& command,
                                      const std::vector<std::string>& environment, const std::string& working_directory,
                                      const HostPrograms& programs = {});

/// Throws DeploymentError (roles.<name>.host) for a host that is not local, netns:NAME or an ssh destination.
void check_host(const Deployment& deployment, const RoleSpec& role);

/// The transport the roles use: transport auto means udp when the roles are on more than one host.
TransportMode effective_transport(const Deployment& deployment);

/// Whether any role (or the discovery server) runs on a host other than this one.
bool spans_hosts(const Deployment& deployment);

/// The network the roles use: network auto means host when every role is local, lan otherwise.
NetworkMode effective_network(const Deployment& deployment);

/// Throws DeploymentError when a deployment spans hosts without saying security (keystore or none), keeps a
/// multi-host run on network host, combines a keystore with a Discovery Server, or names a keystore that lacks a
/// local role's files.
void check_network_and_security(const Deployment& deployment, int robot_id);

/// The environment every role gets (K=V each), from the deployment's discovery, transport, network and security.
std::vector<std::string> role_environment(const Deployment& deployment);

struct RolePlan {
  std::string name;
  std::filesystem::path command;         ///< resolved, absolute
  std::vector<std::string> argv;         ///< what is executed; argv[0] is the program run
  std::vector<std::string> environment;  ///< K=V added to the launcher's environment (local and netns hosts)
  std::string host;
  bool finishes_run = false;
  bool required = true;
};

/// Checks hosts, resolves commands and builds every role's argv, in deployment order. With discovery mode
/// server and start_server, the first plan is the role discovery_server: <discovery.command> -i 0 -l IP -p PORT
/// on discovery.host (mrlc_discovery_server by default, found like a role's command), required, not finishing the
/// run.
std::vector<RolePlan> plan_roles(const Deployment& deployment, const SearchPaths& search,
                                 const CommonArguments& common);

}  // namespace mrlc::launch
