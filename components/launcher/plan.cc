#include "plan.h"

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
  return out;
}

std::vector<std::string> host_prefix(const std::string& host) {
  // Later: {"ssh", host, "--"} or {"ip", "netns", "exec", name}; command resolution and the run directory
  // then refer to that host.
  (void)host;
  return {};
}

namespace {
const std::string kDeploymentDir = "{deployment_dir}";
}  // namespace

void check_host(const Deployment& deployment, const RoleSpec& role) {
  if (role.host == "local") return;
  throw DeploymentError(deployment.file, "roles." + role.name + ".host",
                        "role " + role.name + ": host '" + role.host + "': only local hosts are supported so far");
}

std::vector<RolePlan> plan_roles(const Deployment& deployment, const SearchPaths& search, const CommonArguments& common) {
  std::vector<RolePlan> plans;
  for (const auto& role : deployment.roles) {
    check_host(deployment, role);
    RolePlan plan;
    plan.name = role.name;
    plan.command = resolve_command(deployment, role, search);
    plan.host = role.host;
    plan.finishes_run = role.finishes_run;
    plan.required = role.required;
    plan.argv = host_prefix(role.host);
    plan.argv.push_back(plan.command.string());
    for (std::string arg : role.args) {  // {deployment_dir}: where the deployment file is, for data files beside it
      for (auto at = arg.find(kDeploymentDir); at != std::string::npos; at = arg.find(kDeploymentDir))
        arg.replace(at, kDeploymentDir.size(), deployment.directory.string());
      plan.argv.push_back(arg);
    }
    const auto common_args = common_arguments(common, role.name);
    plan.argv.insert(plan.argv.end(), common_args.begin(), common_args.end());
    plans.push_back(std::move(plan));
  }
  return plans;
}

}  // namespace mrlc::launch
