// mrlc_launch: starts the roles of a deployment (plant, servo, force_sensor, learner, logger) as separate
// processes, prints their output, and stops them all when the run is complete, fails or is interrupted.
//
//   mrlc_launch [--deployment FILE] [--config F]... [--set k=v]... [--trials K] [--out DIR] [--domain D]
//               [--robot-id R] [--log-level L] [--stop-timeout-s S] [--discovery-server IPv4:PORT]
//
// Every line of every role, and the launcher's own log, goes to DIR/logs/<role>.log (DIR/logs/launch.log);
// the terminal shows the table, warnings and errors (and where the logs are); --log-level L shows L and up.
//
// Exit status: 0 the run completed (or was interrupted) and every role ended cleanly, 1 a role failed or
// did not end cleanly, 2 a refused command line, configuration, deployment or run directory (checked before
// any process starts: nothing was started).
#include <spdlog/spdlog.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <exception>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "deployment.h"
#include "logging.h"
#include "mrlc/config_loader.h"
#include "mrlc/data_files.h"
#include "mrlc/run_files.h"
#include "physics_engines.h"
#include "plan.h"
#include "process.h"
#include "supervisor.h"

namespace {

namespace fs = std::filesystem;
using namespace mrlc::launch;

struct Options {
  std::string deployment = "deploy/local.yaml";
  std::vector<std::string> configs;
  std::vector<std::string> overrides;
  std::optional<int> trials;
  std::string out;
  bool resume = false;
  bool keep_shm = false;
  int domain = 0;
  int robot_id = 0;
  std::optional<std::string> log_level;  ///< the roles' level (default info) and the terminal's (default warn)
  double stop_timeout_s = 2.0;
  std::string discovery_server;
  std::string keystore;
};

/// 128 random bits as hex, from the kernel's generator: the token that tells this launch's roles from others.
std::string random_run_token() {
  std::ifstream random("/dev/urandom", std::ios::binary);
  unsigned char bytes[16] = {};
  if (!random.read(reinterpret_cast<char*>(bytes), sizeof bytes))
    throw std::runtime_error("cannot read /dev/urandom for the run token");
  static const char* hex = "0123456789abcdef";
  std::string token;
  for (unsigned char b : bytes) {
    token += hex[b >> 4];
    token += hex[b & 15];
  }
  return token;
}

constexpr const char* kFooter = R"(Deployment file (YAML), roles started in file order:
  roles:
    logger: {command: mrlc_logger, args: [], host: local, finishes_run: true, required: true}
args, host, finishes_run (default false) and required (default true) are optional.
A command without '/' is looked for beside mrlc_launch, then on PATH; a relative one with '/' is
relative to the deployment file's directory.
host: local (default); netns:NAME runs the role in that network namespace (ip netns exec NAME, as
root); [user@]machine runs it over ssh (key-based, BatchMode, -tt; the same paths there: the command,
--config files and the run directory, relative to this working directory).
Optional top-level keys:
  discovery: {mode: multicast}       default: DDS multicast discovery
  discovery: {mode: server, server: IPv4:PORT, start_server: true, host: local,
              command: mrlc_discovery_server}
                                     every role a client of that Fast DDS Discovery Server
                                     (MRLC_DDS_DISCOVERY_SERVER); start_server: the launcher runs
                                     <command> -i 0 -l IP -p PORT on host, as role
                                     discovery_server, and stops it at the end
  transport: auto | builtin | udp    builtin: UDPv4 + shared memory; udp: UDPv4 only
                                     (MRLC_DDS_TRANSPORT=udp); auto: udp when the roles are on more
                                     than one host
  network: auto | host | lan         host: shared memory and loopback only, nothing outside this
                                     host reaches the run (MRLC_DDS_NETWORK=host); lan: every
                                     interface; auto: host when every role is local, lan otherwise
  security: {keystore: DIR} | none   DDS Security with that keystore (deploy/keys init DIR; relative
                                     to the deployment file): each role authenticates as itself and
                                     may write only its own topics (MRLC_DDS_KEYSTORE). Required (or
                                     none, with a warning) when the roles span more than one host.
  pause_tolerance_s: S               every role's --pause-tolerance-s: how long a stopped peer (SIGSTOP,
                                     a suspended machine) is waited for (default 20)

Every role announces this launch's random token (MRLC_RUN_TOKEN) in discovery and uses a sample only
when its writer is this launch's process of the role that owns the topic; other writers' samples are
rejected, counted and logged.

Every role runs as: <command> <args...> --config F... --set k=v... [--set experiment.trials=K]
  --domain D --robot-id R --run-dir DIR --log-level L --role NAME
Its output is printed as "[role] line" (stderr to stderr); stdout lines starting with "|table| " are
printed bare, without the marker. Every line of a role also goes to DIR/logs/<role>.log (appended; the
launcher's own log to DIR/logs/launch.log). Without --log-level, the roles log at info into those files
and the terminal shows only the table, warnings, errors and the lines that are no log line (a crash, a
library's own message); --log-level L: the roles log at L, and the terminal shows every line of L and up.

The run is complete when every finishes_run role has exited 0; the other roles then get SIGTERM, and
SIGKILL after --stop-timeout-s. A required role that ends earlier, or a finishes_run role that exits
non-zero, fails the run (exit 1). SIGINT, SIGTERM or SIGHUP stop every role the same way; a second
one kills them at once.
Roles are expected to exit 0 on SIGTERM. DIR/launch.yaml records every process and how it ended.
A role that is stopped (SIGSTOP, SIGTSTP, a debugger) is no failure to the launcher: it logs "role X
(pid P) is stopped" once, and "role X resumed after N s" when it runs again.

Fast DDS shared memory: while a role runs, the launcher notes the segments it owns (the
/dev/shm/fastrtps_<hex> whose lock fastrtps_<hex>_el the process holds open). A role killed by a
signal (a crash, or SIGKILL after --stop-timeout-s) leaves them behind: the launcher removes those,
when no live process holds their lock, and logs them (--keep-shm: leaves them). It never touches the
domain's shared port segments (fastrtps_port<N>) nor any other program's files, and it does not run
'fastdds shm clean', which would remove those of every Fast DDS program on the host.

At least one --config is required: the launcher loads and checks the configuration (the --config files,
the --set overrides and --trials) as every role will, and refuses it before anything starts.
A relative --deployment or --config that is not in the working directory is the installed copy, if any:
<directory of mrlc_launch>/../share/mrlc/<path> (the Debian package: /usr/share/mrlc/deploy/local.yaml,
/usr/share/mrlc/config/seiko_tt3000.yaml).

Exit status: 0 complete or interrupted, every role ended cleanly; 1 failed, or a role did not end
cleanly; 2 a refused command line, configuration, deployment or run directory: nothing started.)";

/// Refuses command-line values that every role would refuse; returns an empty string when all is well.
std::string check_options(const Options& options) {
  if (options.configs.empty())
    return "--config is required: every role reads its configuration from the --config files (for example "
           "--config config/seiko_tt3000.yaml, as deploy/launch does); nothing was started";
  std::error_code error;
  for (const auto& file : options.configs)
    if (!fs::is_regular_file(file, error)) return "--config " + file + ": configuration file not found";
  for (const auto& assignment : options.overrides) {
    const auto equals = assignment.find('=');
    if (equals == std::string::npos || equals == 0)
      return "--set " + assignment + ": malformed override, expected key.path=value";
  }
  // The configuration every role will load (plan.h: --set experiment.trials=K comes after the overrides).
  std::vector<std::string> overrides = options.overrides;
  if (options.trials) overrides.push_back("experiment.trials=" + std::to_string(*options.trials));
  try {
    const mrlc::LoadedConfig loaded = mrlc::load_config(options.configs, overrides);
    // The plant's engine builds its model now (MuJoCo compiles its MJCF): a refusal names the key and the
    // engine's own message before any process starts.
    if (const std::string refused = mrlc::check_physics_engine(loaded.config); !refused.empty())
      return "configuration refused: " + refused + "; nothing was started";
  } catch (const mrlc::ConfigError& e) {
    return std::string("configuration refused: ") + e.what() + "; nothing was started";
  }
  return "";
}

std::string current_directory() {
  std::error_code error;
  const fs::path cwd = fs::current_path(error);
  return error ? std::string() : cwd.string();
}

/// The command line: every option into `options`.
void add_command_line(CLI::App& app, Options& options) {
  app.footer(kFooter);
  app.add_option("--deployment", options.deployment,
                 "deployment file: the roles, their commands and hosts (given more than once: the last one)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast)
      ->capture_default_str();
  app.add_option(
      "--config", options.configs,
      "configuration overlay passed to every role, in order (at least one; checked here before anything starts)");
  app.add_option("--set", options.overrides, "override key.path=value passed to every role, in order");
  app.add_option("--trials", options.trials, "number of trials: adds --set experiment.trials=K after the --set")
      ->check(CLI::PositiveNumber);
  app.add_option("--out", options.out, "run directory (default runs/<UTC timestamp>); refused if it holds a run");
  app.add_flag("--resume", options.resume,
               "continue the run in --out DIR from the learner's last completed trial (its learner_state.csv)");
  app.add_flag("--keep-shm", options.keep_shm,
               "leave the Fast DDS shared memory of a role killed by a signal in /dev/shm (by default the launcher "
               "removes that role's own segments, and nothing else)");
  app.add_option("--domain", options.domain, "DDS domain id passed to every role")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--robot-id", options.robot_id, "robot id passed to every role")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--log-level", options.log_level,
                 "trace, debug, info, warn, error, critical, off: every role's level and this launcher's, and what "
                 "the terminal shows (default: the roles log at info into DIR/logs/, the terminal shows warn and up)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  app.add_option("--stop-timeout-s", options.stop_timeout_s, "seconds between SIGTERM and SIGKILL when stopping roles")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--keystore", options.keystore,
                 "DDS Security with this keystore (deploy/keys init DIR): replaces the deployment's security key");
  app.add_option("--discovery-server", options.discovery_server,
                 "discovery through this Fast DDS Discovery Server (IPv4:PORT): sets the deployment's discovery "
                 "mode server and server (start_server and host as in the file, default: started here)");
}

/// The deployment file with what the command line replaces in it (--discovery-server, --keystore); nullopt,
/// the error logged, for a --discovery-server that is no IPv4:PORT. Throws DeploymentError.
std::optional<Deployment> deployment_of(const Options& options) {
  Deployment deployment = load_deployment(options.deployment);
  if (!options.discovery_server.empty()) {
    DiscoverySpec& discovery = deployment.discovery;
    std::string reason;
    if (!parse_server_address(options.discovery_server, discovery.address, discovery.port, reason)) {
      spdlog::error("--discovery-server {}: {}", options.discovery_server, reason);
      return std::nullopt;
    }
    discovery.mode = DiscoveryMode::kServer;
    discovery.server = options.discovery_server;
    for (const auto& role : deployment.roles)
      if (discovery.start_server && role.name == kDiscoveryServerRole)
        throw DeploymentError(deployment.file, "roles." + role.name,
                              "this role name is taken by the discovery server that the launcher starts");
  }
  if (!options.keystore.empty()) {
    deployment.security.mode = SecurityMode::kKeystore;
    deployment.security.keystore = fs::absolute(options.keystore).lexically_normal();
  }
  return deployment;
}

/// What launch.yaml records of the deployment: discovery, transport, network, security and the file; warns
/// when the roles span hosts without security, since anything on that network could then command the robot.
void describe_deployment(const Deployment& deployment, const Options& options, LaunchInfo& info) {
  info.discovery =
      deployment.discovery.mode == DiscoveryMode::kServer
          ? std::string("server ") + deployment.discovery.server +
                (deployment.discovery.start_server ? " (started on " + deployment.discovery.host + ")" : "")
          : std::string("multicast");
  info.transport = transport_mode_name(effective_transport(deployment));
  info.network = network_mode_name(effective_network(deployment));
  info.security = deployment.security.mode == SecurityMode::kKeystore
                      ? "keystore " + deployment.security.keystore.string()
                      : std::string("none");
  if (deployment.security.mode == SecurityMode::kNone && spans_hosts(deployment))
    spdlog::warn(
        "security: none, and the roles span more than one host: any program on that network can read "
        "every topic and command the robot (a keystore prevents it: deploy/keys init DIR)");
  info.deployment = fs::absolute(options.deployment).lexically_normal().string();
}

/// The arguments every role is started with (plan.h), with a new run token for this launch.
CommonArguments common_arguments(const Options& options, const Deployment& deployment, const fs::path& run_directory,
                                 const std::string& log_level, const std::string& working_directory) {
  CommonArguments common;
  common.configs = options.configs;
  common.overrides = options.overrides;
  common.trials = options.trials;
  common.domain = options.domain;
  common.robot_id = options.robot_id;
  common.run_directory = run_directory.string();
  common.log_level = log_level;
  common.working_directory = working_directory;
  common.run_token = random_run_token();
  common.pause_tolerance_s = deployment.pause_tolerance_s;
  return common;
}

/// --resume: makes the interrupted run's files agree (a kill or a full disk may have left a half trial), so
/// that the roles find the saved state in the directory, and keeps the record of the earlier launch. Returns
/// false when the run is complete: nothing to resume. Throws std::exception when the run cannot be resumed.
bool prepare_resume_of(const Options& options, const fs::path& run_directory) {
  if (options.out.empty()) throw std::runtime_error("--resume needs --out DIR, the run directory to continue");
  std::vector<std::string> overrides = options.overrides;
  if (options.trials) overrides.push_back("experiment.trials=" + std::to_string(*options.trials));
  const mrlc::LoadedConfig loaded = mrlc::load_config(options.configs, overrides);
  if (!fs::exists(run_directory / "config.yaml")) {
    if (fs::exists(run_directory / "summary.csv") || fs::exists(run_directory / "steps.csv"))
      throw std::runtime_error("cannot resume " + run_directory.string() + ": it has no config.yaml");
    spdlog::info("{} holds no trial: the run starts at trial 0", run_directory.string());
    return true;
  }
  std::ifstream previous(run_directory / "config.yaml");
  const std::string before((std::istreambuf_iterator<char>(previous)), std::istreambuf_iterator<char>());
  if (before != loaded.effective_yaml)
    throw std::runtime_error("cannot resume " + run_directory.string() +
                             " with another configuration than its config.yaml (give the same --config, --set "
                             "and --trials as the run had)");
  const mrlc::ResumePoint point = mrlc::prepare_resume(run_directory, loaded.config.task.steps);
  for (const std::string& repair : point.repairs) spdlog::warn("resume: {}", repair);
  if (point.complete(loaded.config.experiment.trials)) {
    notice(fmt::format("{} is complete: all {} trials were run ({} recorded); nothing to resume",
                       run_directory.string(), loaded.config.experiment.trials, point.recorded_trials));
    return false;
  }
  if (fs::exists(run_directory / "launch.yaml")) mrlc::keep_until_trial(run_directory, "launch.yaml", point.next_trial);
  spdlog::info("resuming {} at trial {} ({} trials recorded)", run_directory.string(), point.next_trial,
               point.recorded_trials);
  return true;
}

/// Starts the roles and supervises them to the end of the run: its exit status.
int supervise(std::vector<RolePlan> plans, const Options& options, LaunchInfo info, const fs::path& run_directory,
              const fs::path& log_directory, spdlog::level::level_enum print_level) {
  SignalChannel signals;
  info.started = std::chrono::system_clock::now();
  notice(fmt::format("run directory {}; deployment {}: {} role{}", run_directory.string(), options.deployment,
                     plans.size(), plans.size() == 1 ? "" : "s"));
  std::string names;
  for (const auto& plan : plans) names += (names.empty() ? "" : ", ") + plan.name;
  notice(fmt::format("logs: {}/<role>.log ({}; launch.log: this launcher){}", log_directory.string(), names,
                     print_level > spdlog::level::info ? "; printed here: the table, warnings and errors "
                                                         "(--log-level info: every line)"
                                                       : ""));
  if (info.discovery != "multicast" || info.transport != "builtin" || info.network != "host" || info.security != "none")
    spdlog::info("discovery: {}; transport: {}; network: {}; security: {}", info.discovery, info.transport,
                 info.network, info.security);
  SupervisorOptions supervisor_options;
  supervisor_options.stop_timeout_s = options.stop_timeout_s;
  supervisor_options.record_path = run_directory / "launch.yaml";
  supervisor_options.info = info;
  supervisor_options.remove_crashed_shm = !options.keep_shm;
  supervisor_options.log_directory = log_directory;
  supervisor_options.print_level = print_level;
  Supervisor supervisor(std::move(plans), supervisor_options, signals);
  return supervisor.run();
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{
      "Starts the MRLC roles of a deployment as separate processes and supervises them until the run is "
      "complete, fails or is interrupted."};
  add_command_line(app, options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == 0 ? 0 : 2;
  }
  // A deployment or configuration named by its path in the checkout (deploy/local.yaml, config/...) that is not
  // in the working directory: the installed copy beside this program (mrlc/data_files.h), which the roles
  // then get by its full path.
  options.deployment = mrlc::find_data_file(options.deployment);
  for (std::string& file : options.configs) file = mrlc::find_data_file(file);
  const std::string log_level = options.log_level.value_or("info");
  const spdlog::level::level_enum file_level = spdlog::level::from_str(log_level);
  const spdlog::level::level_enum print_level = options.log_level ? file_level : spdlog::level::warn;
  set_up_launcher_log(print_level, file_level);

  // Everything is checked before anything starts: a refusal (exit 2) leaves nothing behind.
  if (const std::string problem = check_options(options); !problem.empty()) {
    spdlog::error("{}", problem);
    return 2;
  }

  LaunchInfo info;
  info.version = MRLC_VERSION;
  info.command_line.assign(argv, argv + argc);
  info.working_directory = current_directory();
  info.stop_timeout_s = options.stop_timeout_s;

  std::vector<RolePlan> plans;
  fs::path run_directory;
  try {
    const std::optional<Deployment> deployment = deployment_of(options);
    if (!deployment) return 2;
    describe_deployment(*deployment, options, info);
    run_directory = options.out.empty() ? mrlc::default_run_directory() : fs::path(options.out);
    plans = plan_roles(*deployment, SearchPaths::current(),
                       common_arguments(options, *deployment, run_directory, log_level, info.working_directory));
  } catch (const DeploymentError& e) {
    spdlog::error("deployment refused: {}", e.what());
    return 2;
  }
  std::optional<mrlc::RunDirectoryLock> lock;  // this launch writes the run directory, its roles with it
  try {
    lock.emplace(run_directory, "mrlc_launch");  // before anything in it is looked at or changed
    if (options.resume) {
      if (!prepare_resume_of(options, run_directory)) return 0;
    } else {
      mrlc::create_run_directory(run_directory);
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  info.run_directory = run_directory.string();
  const fs::path log_directory = run_directory / "logs";
  {
    std::error_code error;
    fs::create_directories(log_directory, error);
    if (error) {
      spdlog::error("cannot create {}: {}", log_directory.string(), error.message());
      return 2;
    }
  }
  log_launcher_to_file(log_directory / "launch.log");

  try {
    return supervise(std::move(plans), options, info, run_directory, log_directory, print_level);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
