#include "plan.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "mrlc/environment.h"

namespace mrlc::launch {

std::vector<std::string> common_arguments(const CommonArguments& common, const std::string& role) {
  std::vector<std::string> out;
  for (const auto& file : common.configs) out.insert(out.end(), {"--config", file});
  for (const auto& assignment : common.overrides) out.insert(out.end(), {"--set", assignment});
  if (common.trials) out.insert(out.end(), {"--set", "experiment.trials=" + std::to_string(*common.trials)});
  out.insert(out.end(), {"--domain", std::to_string(common.domain)});
  out.insert(out.end(), {"--robot-id", std::to_string(common.robot_id)});
  out.insert(out.end(), {"--run-dir", common.run_directory});
  out.insert(out.end(), {"--log-level", common.log_level});
  out.insert(out.end(), {"--role", role});
  if (common.pause_tolerance_s) {
    std::ostringstream seconds;
    seconds << *common.pause_tolerance_s;
    out.insert(out.end(), {"--pause-tolerance-s", seconds.str()});
  }
  return out;
}

HostPrograms HostPrograms::find(const SearchPaths& search) {
  HostPrograms programs;
  // ip lives in /usr/sbin or /sbin, which a user's PATH may lack.
  const std::string path = search.path_variable + ":/usr/sbin:/sbin:/usr/bin:/bin";
  if (const auto ip = find_on_path("ip", path); !ip.empty()) programs.ip = ip.string();
  if (const auto ssh = find_on_path("ssh", path); !ssh.empty()) programs.ssh = ssh.string();
  return programs;
}

std::string shell_quote(const std::string& word) {
  const bool safe = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.' || c == '/' || c == ':' || c == '=' || c == '@' || c == ',' || c == '+';
  });
  if (safe) return word;
  std::string out = "'";
  for (char c : word) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

std::vector<std::string> host_prefix(const std::string& host, const HostPrograms& programs) {
  Host parsed;
  std::string reason;
  if (!parse_host(host, parsed, reason) || parsed.kind != Host::Kind::kNetns) return {};
  return {programs.ip, "netns", "exec", parsed.name};
}

std::vector<std::string> host_command(const std::string& host, const std::vector<std::string>& command,
                                      const std::vector<std::string>& environment, const std::string& working_directory,
                                      const HostPrograms& programs) {
  Host parsed;
  std::string reason;
  if (!parse_host(host, parsed, reason)) return command;
  if (parsed.kind != Host::Kind::kSsh) {
    std::vector<std::string> argv = host_prefix(host, programs);
    argv.insert(argv.end(), command.begin(), command.end());
    return argv;
  }
  std::string remote;
  if (!working_directory.empty()) remote = "cd " + shell_quote(working_directory) + " && ";
  remote += "exec";
  if (!environment.empty()) {
    remote += " env";
    for (const auto& assignment : environment) remote += " " + shell_quote(assignment);
  }
  for (const auto& word : command) remote += " " + shell_quote(word);
  return {programs.ssh, "-o", "BatchMode=yes", "-tt", "--", parsed.name, remote};
}

void check_host(const Deployment& deployment, const RoleSpec& role) {
  Host host;
  std::string reason;
  if (!parse_host(role.host, host, reason))
    throw DeploymentError(deployment.file, "roles." + role.name + ".host",
                          "role " + role.name + ": host '" + role.host + "': " + reason);
}

namespace {

/// Throws DeploymentError at key_path when the program that reaches host was not found.
void check_host_program(const Deployment& deployment, const std::string& key_path, const std::string& host_text,
                        const HostPrograms& programs) {
  Host host;
  std::string reason;
  if (!parse_host(host_text, host, reason)) return;
  if (host.kind == Host::Kind::kNetns && programs.ip.find('/') == std::string::npos)
    throw DeploymentError(deployment.file, key_path,
                          "host '" + host_text + "': ip not found on PATH (Debian package iproute2)");
  if (host.kind == Host::Kind::kSsh && programs.ssh.find('/') == std::string::npos)
    throw DeploymentError(deployment.file, key_path,
                          "host '" + host_text + "': ssh not found on PATH (Debian package openssh-client)");
}

}  // namespace

TransportMode effective_transport(const Deployment& deployment) {
  if (deployment.transport != TransportMode::kAuto) return deployment.transport;
  std::set<std::string> hosts;
  for (const auto& role : deployment.roles) hosts.insert(role.host);
  return hosts.size() > 1 ? TransportMode::kUdp : TransportMode::kBuiltin;
}

bool spans_hosts(const Deployment& deployment) {
  std::set<std::string> hosts;
  for (const auto& role : deployment.roles) hosts.insert(role.host);
  if (deployment.discovery.mode == DiscoveryMode::kServer && deployment.discovery.start_server)
    hosts.insert(deployment.discovery.host);
  return hosts.size() > 1 || (hosts.size() == 1 && *hosts.begin() != "local");
}

NetworkMode effective_network(const Deployment& deployment) {
  if (deployment.network != NetworkMode::kAuto) return deployment.network;
  return spans_hosts(deployment) ? NetworkMode::kLan : NetworkMode::kHost;
}

void check_network_and_security(const Deployment& deployment, int robot_id) {
  if (effective_network(deployment) == NetworkMode::kHost && spans_hosts(deployment))
    throw DeploymentError(deployment.file, "network",
                          "network host keeps the run on this host's loopback and shared memory, but roles run on "
                          "other hosts (netns or ssh): say network: lan");
  const SecuritySpec& security = deployment.security;
  if (security.mode == SecurityMode::kUnset && spans_hosts(deployment))
    throw DeploymentError(deployment.file, "security",
                          "the roles span more than one host, so anything on that network could drive the robot: give "
                          "a keystore (security: {keystore: DIR}, or mrlc_launch --keystore DIR; deploy/keys init DIR "
                          "makes one), or say security: none to run unsecured");
  if (security.mode != SecurityMode::kKeystore) return;
  if (deployment.discovery.mode == DiscoveryMode::kServer)
    throw DeploymentError(
        deployment.file, "security",
        "DDS Security with a Discovery Server is not supported yet (the server would need an identity "
        "of its own): use multicast discovery with a keystore");
  std::vector<std::string> files = {"public/identity_ca.cert.pem", "public/permissions_ca.cert.pem",
                                    "public/governance.p7s"};
  for (const auto& role : deployment.roles) {
    Host host;
    std::string reason;
    if (!parse_host(role.host, host, reason) || host.kind == Host::Kind::kSsh) continue;  // checked over there
    for (const char* file : {"cert.pem", "key.pem", "permissions.p7s"})
      files.push_back("enclaves/robot" + std::to_string(robot_id) + "/" + role.name + "/" + file);
  }
  for (const auto& file : files) {
    std::error_code error;
    if (!std::filesystem::is_regular_file(security.keystore / file, error))
      throw DeploymentError(deployment.file, "security.keystore",
                            "keystore " + security.keystore.string() + " has no " + file +
                                " (deploy/keys init DIR --deployment FILE --robots N makes every role's files)");
  }
}

std::vector<std::string> role_environment(const Deployment& deployment) {
  std::vector<std::string> environment;
  if (effective_transport(deployment) == TransportMode::kUdp)
    environment.push_back(mrlc::environment::assignment(mrlc::environment::kTransport, "udp"));
  if (effective_network(deployment) == NetworkMode::kHost)
    environment.push_back(mrlc::environment::assignment(mrlc::environment::kNetwork, "host"));
  if (deployment.security.mode == SecurityMode::kKeystore)
    environment.push_back(
        mrlc::environment::assignment(mrlc::environment::kKeystore, deployment.security.keystore.string()));
  if (deployment.discovery.mode == DiscoveryMode::kServer)
    environment.push_back(
        mrlc::environment::assignment(mrlc::environment::kDiscoveryServer,
                                      deployment.discovery.address + ":" + std::to_string(deployment.discovery.port)));
  return environment;
}

namespace {

const std::string kDeploymentDir = "{deployment_dir}";

RolePlan discovery_server_plan(const Deployment& deployment, const SearchPaths& search, const CommonArguments& common,
                               const HostPrograms& programs) {
  RoleSpec server;
  server.name = kDiscoveryServerRole;
  server.command = deployment.discovery.command;
  server.host = deployment.discovery.host;
  RolePlan plan;
  plan.name = server.name;
  try {
    plan.command = resolve_command(deployment, server, search);
  } catch (const DeploymentError& e) {
    throw DeploymentError(
        deployment.file, "discovery.command",
        "the discovery server: " + e.reason() +
            " (mrlc_discovery_server is built beside mrlc_launch; or set start_server: false and start "
            "a server yourself)");
  }
  plan.host = server.host;
  plan.required = true;
  plan.finishes_run = false;
  const std::vector<std::string> command = {plan.command.string(),
                                            "-i",
                                            "0",
                                            "-l",
                                            deployment.discovery.address,
                                            "-p",
                                            std::to_string(deployment.discovery.port)};
  plan.argv = host_command(server.host, command, {}, common.working_directory, programs);
  return plan;
}

}  // namespace

std::vector<RolePlan> plan_roles(const Deployment& deployment, const SearchPaths& search,
                                 const CommonArguments& common) {
  check_network_and_security(deployment, common.robot_id);
  std::vector<RolePlan> plans;
  const HostPrograms programs = HostPrograms::find(search);
  if (deployment.discovery.mode == DiscoveryMode::kServer && deployment.discovery.start_server) {
    check_host_program(deployment, "discovery.host", deployment.discovery.host, programs);
    plans.push_back(discovery_server_plan(deployment, search, common, programs));
  }
  std::vector<std::string> environment = role_environment(deployment);
  if (!common.run_token.empty())
    environment.push_back(mrlc::environment::assignment(mrlc::environment::kRunToken, common.run_token));
  for (const auto& role : deployment.roles) {
    check_host(deployment, role);
    check_host_program(deployment, "roles." + role.name + ".host", role.host, programs);
    RolePlan plan;
    plan.name = role.name;
    plan.command = resolve_command(deployment, role, search);
    plan.host = role.host;
    plan.finishes_run = role.finishes_run;
    plan.required = role.required;
    std::vector<std::string> command = {plan.command.string()};
    for (std::string arg : role.args) {  // {deployment_dir}: where the deployment file is, for data files beside it
      for (auto at = arg.find(kDeploymentDir); at != std::string::npos; at = arg.find(kDeploymentDir))
        arg.replace(at, kDeploymentDir.size(), deployment.directory.string());
      command.push_back(arg);
    }
    const auto common_args = common_arguments(common, role.name);
    command.insert(command.end(), common_args.begin(), common_args.end());
    plan.argv = host_command(role.host, command, environment, common.working_directory, programs);
    Host host;
    std::string reason;
    parse_host(role.host, host, reason);
    if (host.kind != Host::Kind::kSsh) plan.environment = environment;
    plans.push_back(std::move(plan));
  }
  return plans;
}

}  // namespace mrlc::launch
