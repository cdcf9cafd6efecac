// Unit tests of mrlc_launcher: the deployment file, command resolution, the roles' argv, the output lines,
// launch.yaml, and the supervisor on small shell commands.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "deployment.h"
#include "output.h"
#include "plan.h"
#include "proc_state.h"
#include "process.h"
#include "record.h"
#include "shm.h"
#include "supervisor.h"

namespace {

namespace fs = std::filesystem;
using namespace mrlc::launch;

/// A fresh directory, removed with everything in it at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "mrlc-launcher-test.XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code error;
    fs::remove_all(path_, error);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

  fs::path write(const std::string& name, const std::string& text, bool executable = false) const {
    const fs::path file = path_ / name;
    fs::create_directories(file.parent_path());
    std::ofstream(file) << text;
    if (executable) fs::permissions(file, fs::perms::owner_all, fs::perm_options::replace);
    return file;
  }

 private:
  fs::path path_;
};

Deployment parse(const std::string& text) { return parse_deployment(text, "test.yaml", "/deploy"); }

/// The what() of the DeploymentError that parsing text throws, or "" if it does not throw.
std::string parse_error(const std::string& text) {
  try {
    parse(text);
  } catch (const DeploymentError& e) {
    return e.what();
  }
  return "";
}

// ---------------------------------------------------------------------------------------------------------
// The deployment file.

TEST(LaunchDeployment, TheDefaultDeploymentHasTheFiveRolesInOrder) {
  const Deployment deployment = load_deployment(std::string(MRLC_SOURCE_DIR) + "/deploy/local.yaml");
  ASSERT_EQ(deployment.roles.size(), 5u);
  const std::vector<std::string> names = {"logger", "learner", "force_sensor", "servo", "plant"};
  for (std::size_t i = 0; i < names.size(); ++i) {
    const RoleSpec& role = deployment.roles[i];
    EXPECT_EQ(role.name, names[i]);
    EXPECT_EQ(role.command, "mrlc_" + names[i]);
    EXPECT_TRUE(role.args.empty());
    EXPECT_EQ(role.host, "local");
    EXPECT_TRUE(role.required);
    EXPECT_EQ(role.finishes_run, i < 2) << role.name;
  }
  EXPECT_EQ(deployment.directory, fs::path(MRLC_SOURCE_DIR) / "deploy");
}

TEST(LaunchDeployment, TheExampleDeploymentsForDiscoveryAndHostsAreValid) {
  const std::string examples = std::string(MRLC_SOURCE_DIR) + "/deploy/examples/";
  const Deployment server = load_deployment(examples + "discovery-server.yaml");
  EXPECT_EQ(server.discovery.mode, DiscoveryMode::kServer);
  EXPECT_EQ(server.discovery.server, "127.0.0.1:11811");
  EXPECT_EQ(effective_transport(server), TransportMode::kBuiltin);
  const Deployment netns = load_deployment(examples + "netns-hosts.yaml");
  EXPECT_EQ(netns.roles.size(), 5u);
  EXPECT_EQ(netns.roles[4].host, "netns:mrlc-a");
  EXPECT_EQ(effective_transport(netns), TransportMode::kUdp);
  EXPECT_EQ(netns.security.mode, SecurityMode::kKeystore);
  EXPECT_EQ(netns.security.keystore, fs::path(MRLC_SOURCE_DIR) / "keys");
  const Deployment ssh = load_deployment(examples + "ssh-hosts.yaml");
  EXPECT_EQ(ssh.roles[3].host, "robot@servo-pc");
  EXPECT_EQ(role_environment(ssh),
            (std::vector<std::string>{"MRLC_DDS_TRANSPORT=udp",
                                      "MRLC_DDS_KEYSTORE=" + (fs::path(MRLC_SOURCE_DIR) / "keys").string()}));
}

TEST(LaunchDeployment, NetworkAndSecurityKeys) {
  const Deployment local = parse("roles:\n  a: {command: x}\n");
  EXPECT_FALSE(spans_hosts(local));
  EXPECT_EQ(effective_network(local), NetworkMode::kHost);
  EXPECT_EQ(role_environment(local), (std::vector<std::string>{"MRLC_DDS_NETWORK=host"}));
  const Deployment lan = parse("network: lan\nroles:\n  a: {command: x}\n");
  EXPECT_EQ(effective_network(lan), NetworkMode::kLan);
  EXPECT_TRUE(role_environment(lan).empty());
  const Deployment keyed = parse("security: {keystore: keys}\nroles:\n  a: {command: x}\n");
  EXPECT_EQ(keyed.security.mode, SecurityMode::kKeystore);
  EXPECT_EQ(keyed.security.keystore, fs::path("/deploy/keys"));  // relative to the deployment's directory
  EXPECT_EQ(role_environment(keyed),
            (std::vector<std::string>{"MRLC_DDS_NETWORK=host", "MRLC_DDS_KEYSTORE=/deploy/keys"}));
  EXPECT_EQ(parse("security: none\nroles:\n  a: {command: x}\n").security.mode, SecurityMode::kNone);
  EXPECT_NE(
      parse_error("security: sign\nroles:\n  a: {command: x}\n").find("test.yaml: security: expected none or a map"),
      std::string::npos);
  EXPECT_NE(
      parse_error("network: wan\nroles:\n  a: {command: x}\n").find("test.yaml: network: expected auto, host or lan"),
      std::string::npos);
  EXPECT_NE(
      parse_error("security: {keystore: k, key: x}\nroles:\n  a: {command: x}\n").find("security.key: unknown key"),
      std::string::npos);
}

TEST(LaunchDeployment, PauseToleranceIsEveryRolesLease) {
  EXPECT_FALSE(parse("roles:\n  a: {command: x}\n").pause_tolerance_s.has_value());
  const Deployment tolerant = parse("pause_tolerance_s: 45.5\nroles:\n  a: {command: x}\n");
  ASSERT_TRUE(tolerant.pause_tolerance_s.has_value());
  EXPECT_DOUBLE_EQ(*tolerant.pause_tolerance_s, 45.5);
  CommonArguments common;
  common.pause_tolerance_s = tolerant.pause_tolerance_s;
  const std::vector<std::string> args = common_arguments(common, "servo");
  const auto at = std::find(args.begin(), args.end(), "--pause-tolerance-s");
  ASSERT_NE(at, args.end());
  ASSERT_NE(at + 1, args.end());
  EXPECT_EQ(*(at + 1), "45.5");
  const std::vector<std::string> without = common_arguments(CommonArguments{}, "servo");
  EXPECT_EQ(std::find(without.begin(), without.end(), "--pause-tolerance-s"), without.end());
  for (const char* bad : {"0", "3601", "soon", "[1]"})
    EXPECT_NE(parse_error(std::string("pause_tolerance_s: ") + bad + "\nroles:\n  a: {command: x}\n")
                  .find("pause_tolerance_s: expected a number of seconds from 1 to 3600"),
              std::string::npos)
        << bad;
}

/// The what() of the DeploymentError that check_network_and_security throws, or "".
std::string security_refusal(const std::string& text) {
  try {
    check_network_and_security(parse(text), 0);
  } catch (const DeploymentError& e) {
    return e.what();
  }
  return "";
}

TEST(LaunchDeployment, SeveralHostsNeedASecurityKeyAndTheLan) {
  const std::string hosts = "roles:\n  a: {command: x}\n  b: {command: y, host: 'netns:n1'}\n";
  EXPECT_TRUE(spans_hosts(parse(hosts)));
  EXPECT_EQ(effective_network(parse(hosts)), NetworkMode::kLan);
  EXPECT_NE(security_refusal(hosts).find("security: the roles span more than one host"), std::string::npos);
  EXPECT_EQ(security_refusal("security: none\n" + hosts), "");
  EXPECT_NE(security_refusal("security: none\nnetwork: host\n" + hosts).find("network: network host keeps the run"),
            std::string::npos);
  // A keystore that lacks a local role's files is refused, naming the file; one made for the roles passes.
  const fs::path keys = fs::temp_directory_path() / ("mrlc-keys-test-" + std::to_string(::getpid()));
  fs::remove_all(keys);
  const std::string keyed = "security: {keystore: '" + keys.string() + "'}\n" + hosts;
  EXPECT_NE(security_refusal(keyed).find("has no public/identity_ca.cert.pem"), std::string::npos);
  for (const char* file :
       {"public/identity_ca.cert.pem", "public/permissions_ca.cert.pem", "public/governance.p7s",
        "enclaves/robot0/a/cert.pem", "enclaves/robot0/a/key.pem", "enclaves/robot0/a/permissions.p7s",
        "enclaves/robot0/b/cert.pem", "enclaves/robot0/b/key.pem"}) {
    fs::create_directories((keys / file).parent_path());
    std::ofstream(keys / file) << "x";
  }
  EXPECT_NE(security_refusal(keyed).find("has no enclaves/robot0/b/permissions.p7s"), std::string::npos);
  std::ofstream(keys / "enclaves/robot0/b/permissions.p7s") << "x";
  EXPECT_EQ(security_refusal(keyed), "");
  EXPECT_NE(security_refusal("discovery: {mode: server, server: '127.0.0.1:1'}\n" + keyed)
                .find("DDS Security with a Discovery Server is not supported"),
            std::string::npos);
  fs::remove_all(keys);
}

TEST(LaunchDeployment, OptionalKeysTakeTheirDefaultsAndOrderIsKept) {
  const Deployment deployment = parse(
      "roles:\n"
      "  zeta: {command: a}\n"
      "  alpha: {command: b, args: [x, '--y', 3], host: local, finishes_run: true, required: false}\n"
      "  extra_role: {command: c}\n");
  ASSERT_EQ(deployment.roles.size(), 3u);
  EXPECT_EQ(deployment.roles[0].name, "zeta");
  EXPECT_EQ(deployment.roles[1].name, "alpha");
  EXPECT_EQ(deployment.roles[2].name, "extra_role");
  const RoleSpec& zeta = deployment.roles[0];
  EXPECT_TRUE(zeta.args.empty());
  EXPECT_EQ(zeta.host, "local");
  EXPECT_FALSE(zeta.finishes_run);
  EXPECT_TRUE(zeta.required);
  const RoleSpec& alpha = deployment.roles[1];
  EXPECT_EQ(alpha.args, (std::vector<std::string>{"x", "--y", "3"}));
  EXPECT_TRUE(alpha.finishes_run);
  EXPECT_FALSE(alpha.required);
  EXPECT_EQ(deployment.file, "test.yaml");
}

TEST(LaunchDeployment, RefusesUnknownKeysWithTheirKeyPath) {
  EXPECT_EQ(
      parse_error("roles:\n  servo: {command: a, colour: red}\n"),
      "test.yaml: roles.servo.colour: unknown key; the keys here are command, args, host, finishes_run, required");
  EXPECT_EQ(parse_error("roles:\n  servo: {comand: a}\n"),
            "test.yaml: roles.servo.comand: unknown key; did you mean command?");
  EXPECT_EQ(parse_error("roles:\n  servo: {command: a}\nhosts: []\n"),
            "test.yaml: hosts: unknown key; the keys here are roles, discovery, transport, network, security, "
            "pause_tolerance_s");
  EXPECT_EQ(parse_error("roles:\n  servo: {command: a}\ndiscovry: {}\n"),
            "test.yaml: discovry: unknown key; did you mean discovery?");
}

TEST(LaunchDeployment, RefusesMissingKeys) {
  EXPECT_EQ(parse_error("roles:\n  servo: {args: [a]}\n"), "test.yaml: roles.servo.command: missing key");
  EXPECT_EQ(parse_error("roles:\n  servo: {}\n"), "test.yaml: roles.servo.command: missing key");
  EXPECT_EQ(parse_error("{}\n"), "test.yaml: roles: missing key");
  EXPECT_EQ(parse_error(""), "test.yaml: roles: missing key (the file is empty)");
  EXPECT_EQ(parse_error("roles: {}\n"), "test.yaml: roles: expected at least one role");
}

TEST(LaunchDeployment, RefusesWrongTypes) {
  EXPECT_EQ(parse_error("roles:\n  servo: {command: a, args: b}\n"),
            "test.yaml: roles.servo.args: expected a sequence of strings, got 'b'");
  EXPECT_EQ(parse_error("roles:\n  servo: {command: a, args: [b, [c]]}\n"),
            "test.yaml: roles.servo.args[1]: expected a string, got a sequence");
  EXPECT_EQ(parse_error("roles:\n  servo: {command: [a]}\n"),
            "test.yaml: roles.servo.command: expected a string, got a sequence");
  EXPECT_EQ(parse_error("roles:\n  servo: {command: }\n"),
            "test.yaml: roles.servo.command: expected a string, got null");
  EXPECT_EQ(parse_error("roles:\n  servo: {command: a, finishes_run: yes}\n"),
            "test.yaml: roles.servo.finishes_run: expected true or false, got 'yes'");
  EXPECT_EQ(parse_error("roles:\n  servo: {command: a, required: 'true'}\n"),
            "test.yaml: roles.servo.required: expected true or false, got 'true'");
  EXPECT_EQ(parse_error("roles:\n  servo: mrlc_servo\n"),
            "test.yaml: roles.servo: expected a map with the key command, got 'mrlc_servo'");
  EXPECT_EQ(parse_error("roles: [servo]\n"),
            "test.yaml: roles: expected a map of roles (name: {command: ...}), got a sequence");
  EXPECT_EQ(parse_error("- roles\n"), "test.yaml: the top level must be a map with the key roles, got a sequence");
}

TEST(LaunchDeployment, RefusesBadRoleNamesAndDuplicates) {
  EXPECT_EQ(parse_error("roles:\n  Servo: {command: a}\n"),
            "test.yaml: roles.Servo: a role name is made of the letters a-z and '_'");
  EXPECT_EQ(parse_error("roles:\n  servo2: {command: a}\n"),
            "test.yaml: roles.servo2: a role name is made of the letters a-z and '_'");
  EXPECT_EQ(parse_error("roles:\n  servo: {command: a}\n  servo: {command: b}\n"),
            "test.yaml: roles.servo: duplicate role");
  EXPECT_EQ(parse_error("roles:\n  servo: {command: a, command: b}\n"),
            "test.yaml: roles.servo.command: duplicate key");
}

TEST(LaunchDeployment, ReportsSyntaxErrorsWithTheLine) {
  const std::string error = parse_error("roles:\n  servo: {command: a\n");
  EXPECT_EQ(error.rfind("test.yaml:", 0), 0u) << error;
  EXPECT_NE(error.find("YAML syntax error"), std::string::npos) << error;
}

TEST(LaunchDeployment, AMissingFileIsRefused) {
  TempDir dir;
  try {
    load_deployment((dir.path() / "none.yaml").string());
    FAIL() << "no error";
  } catch (const DeploymentError& e) {
    EXPECT_EQ(e.reason(), "deployment file not found");
  }
}

TEST(LaunchDeployment, HostsAreLocalNetworkNamespacesOrSshDestinations) {
  Host host;
  std::string reason;
  ASSERT_TRUE(parse_host("local", host, reason));
  EXPECT_EQ(host.kind, Host::Kind::kLocal);
  ASSERT_TRUE(parse_host("netns:mrlc-a", host, reason));
  EXPECT_EQ(host.kind, Host::Kind::kNetns);
  EXPECT_EQ(host.name, "mrlc-a");
  ASSERT_TRUE(parse_host("pc2", host, reason));
  EXPECT_EQ(host.kind, Host::Kind::kSsh);
  EXPECT_EQ(host.name, "pc2");
  ASSERT_TRUE(parse_host("robot@10.0.0.5", host, reason));
  EXPECT_EQ(host.name, "robot@10.0.0.5");
  ASSERT_TRUE(parse_host("ssh:lab-pc.example.org", host, reason));
  EXPECT_EQ(host.kind, Host::Kind::kSsh);
  EXPECT_EQ(host.name, "lab-pc.example.org");
  for (const char* bad : {"netns:", "netns:a b", "-oProxyCommand=x", "a@b@c", "@pc", "pc 2", "ssh:", "x;rm"})
    EXPECT_FALSE(parse_host(bad, host, reason)) << bad;

  EXPECT_EQ(parse_error("roles:\n  servo: {command: a, host: 'pc 2'}\n"),
            "test.yaml: roles.servo.host: role servo: host 'pc 2': expected local, netns:NAME or an ssh destination "
            "[user@]machine");
  EXPECT_EQ(
      parse_error("roles:\n  servo: {command: a, host: 'netns:'}\n"),
      "test.yaml: roles.servo.host: role servo: host 'netns:': a network namespace name is made of letters, digits, "
      "'_', '.' and '-' (expected local, netns:NAME or an ssh destination [user@]machine)");
  const Deployment deployment =
      parse("roles:\n  servo: {command: a, host: pc2}\n  plant: {command: a, host: 'netns:x'}\n");
  EXPECT_NO_THROW(check_host(deployment, deployment.roles[0]));
  EXPECT_NO_THROW(check_host(deployment, deployment.roles[1]));
  EXPECT_TRUE(host_prefix("local").empty());
}

TEST(LaunchDeployment, DiscoveryIsMulticastUnlessAServerIsNamed) {
  const Deployment plain = parse("roles:\n  servo: {command: a}\n");
  EXPECT_EQ(plain.discovery.mode, DiscoveryMode::kMulticast);
  EXPECT_EQ(plain.transport, TransportMode::kAuto);
  const Deployment server = parse(
      "discovery: {mode: server, server: '10.1.2.3:11900', host: 'netns:c'}\ntransport: udp\nroles:\n  servo: "
      "{command: a}\n");
  EXPECT_EQ(server.discovery.mode, DiscoveryMode::kServer);
  EXPECT_EQ(server.discovery.server, "10.1.2.3:11900");
  EXPECT_EQ(server.discovery.address, "10.1.2.3");
  EXPECT_EQ(server.discovery.port, 11900);
  EXPECT_TRUE(server.discovery.start_server);
  EXPECT_EQ(server.discovery.host, "netns:c");
  EXPECT_EQ(server.discovery.command, "mrlc_discovery_server");
  EXPECT_EQ(server.transport, TransportMode::kUdp);
  EXPECT_FALSE(
      parse("discovery: {mode: server, server: '127.0.0.1:1', start_server: false}\nroles:\n  s: {command: a}\n")
          .discovery.start_server);
}

TEST(LaunchDeployment, RefusesBadDiscoveryAndTransport) {
  const std::string roles = "roles:\n  servo: {command: a}\n";
  EXPECT_EQ(parse_error("discovery: {mode: broadcast}\n" + roles),
            "test.yaml: discovery.mode: expected multicast or server, got 'broadcast'");
  EXPECT_EQ(parse_error("discovery: {mode: server}\n" + roles),
            "test.yaml: discovery.server: missing key: mode server needs the server's address, IPv4:port (e.g. "
            "127.0.0.1:11811)");
  EXPECT_EQ(parse_error("discovery: {server: '127.0.0.1:11811'}\n" + roles),
            "test.yaml: discovery.server: only with mode: server (the mode is multicast)");
  EXPECT_EQ(
      parse_error("discovery: {mode: server, server: 'localhost:11811'}\n" + roles),
      "test.yaml: discovery.server: 'localhost' is not an IPv4 address (expected IPv4:port, e.g. 127.0.0.1:11811, got "
      "'localhost:11811')");
  EXPECT_EQ(parse_error("discovery: {mode: server, server: '127.0.0.1'}\n" + roles),
            "test.yaml: discovery.server: expected IPv4:port, e.g. 127.0.0.1:11811, got '127.0.0.1'");
  EXPECT_EQ(parse_error("discovery: {mode: server, server: '127.0.0.1:70000'}\n" + roles),
            "test.yaml: discovery.server: port '70000' is not a number from 1 to 65535 (expected IPv4:port, e.g. "
            "127.0.0.1:11811, got '127.0.0.1:70000')");
  EXPECT_EQ(
      parse_error("discovery: {mode: server, server: '0.0.0.0:11811'}\n" + roles),
      "test.yaml: discovery.server: 0.0.0.0 is not an address the clients can reach: name the server's own address");
  EXPECT_EQ(parse_error("discovery: {mode: server, server: '127.0.0.1:1', start_server: 1}\n" + roles),
            "test.yaml: discovery.start_server: expected true or false, got '1'");
  EXPECT_EQ(parse_error("discovery: {mode: server, server: '127.0.0.1:1', command: [a]}\n" + roles),
            "test.yaml: discovery.command: expected a string, got a sequence");
  EXPECT_EQ(parse_error("discovery: {mode: server, server: '127.0.0.1:1', hots: local}\n" + roles),
            "test.yaml: discovery.hots: unknown key; did you mean host?");
  EXPECT_EQ(parse_error("discovery: {mode: server, server: '127.0.0.1:1', host: 'a b'}\n" + roles),
            "test.yaml: discovery.host: host 'a b': expected local, netns:NAME or an ssh destination [user@]machine");
  EXPECT_EQ(parse_error("discovery: server\n" + roles),
            "test.yaml: discovery: expected a map with the key mode (multicast or server), got 'server'");
  EXPECT_EQ(parse_error("transport: shm\n" + roles), "test.yaml: transport: expected auto, builtin or udp, got 'shm'");
  EXPECT_EQ(
      parse_error("discovery: {mode: server, server: '127.0.0.1:1'}\nroles:\n  discovery_server: {command: a}\n"),
      "test.yaml: roles.discovery_server: this role name is taken by the discovery server that the launcher starts "
      "(discovery.start_server)");
  EXPECT_EQ(parse_error(roles + "roles:\n  x: {command: a}\n"), "test.yaml: roles: duplicate key");
}

// ---------------------------------------------------------------------------------------------------------
// Command resolution.

class LaunchResolve : public ::testing::Test {
 protected:
  void SetUp() override {
    self = dir.path() / "self";
    on_path = dir.path() / "on_path";
    fs::create_directories(self);
    fs::create_directories(on_path);
    dir.write("self/both", "#!/bin/sh\n", true);
    dir.write("on_path/both", "#!/bin/sh\n", true);
    dir.write("on_path/only_on_path", "#!/bin/sh\n", true);
    dir.write("on_path/not_executable", "#!/bin/sh\n", false);
    dir.write("deploy/tools/relative", "#!/bin/sh\n", true);
    deployment = parse_deployment("roles:\n  x: {command: a}\n", "d.yaml", dir.path() / "deploy");
    search.self_directory = self;
    search.path_variable = (dir.path() / "missing").string() + ":" + on_path.string();
  }
  fs::path resolve(const std::string& command) {
    RoleSpec role;
    role.name = "servo";
    role.command = command;
    return resolve_command(deployment, role, search);
  }
  std::string resolve_error(const std::string& command) {
    try {
      resolve(command);
    } catch (const DeploymentError& e) {
      EXPECT_EQ(e.key_path(), "roles.servo.command");
      return e.reason();
    }
    return "";
  }
  TempDir dir;
  fs::path self, on_path;
  Deployment deployment;
  SearchPaths search;
};

TEST_F(LaunchResolve, ABareNameIsLookedForBesideTheLauncherFirstThenOnPath) {
  EXPECT_EQ(resolve("both"), self / "both");
  EXPECT_EQ(resolve("only_on_path"), on_path / "only_on_path");
}

TEST_F(LaunchResolve, ARelativePathIsRelativeToTheDeploymentFile) {
  EXPECT_EQ(resolve("tools/relative"), dir.path() / "deploy/tools/relative");
  EXPECT_EQ(resolve("../on_path/both"), on_path / "both");
}

TEST_F(LaunchResolve, AnAbsolutePathIsTakenAsIs) { EXPECT_EQ(resolve((on_path / "both").string()), on_path / "both"); }

TEST_F(LaunchResolve, MissingOrNonExecutableCommandsNameTheRoleAndTheCommand) {
  const std::string missing = resolve_error("mrlc_nothing");
  EXPECT_EQ(missing.rfind("role servo: command 'mrlc_nothing' not found", 0), 0u) << missing;
  EXPECT_EQ(resolve_error("not_executable").rfind("role servo: command 'not_executable' not found", 0), 0u);
  EXPECT_EQ(resolve_error("tools/none").rfind("role servo: command 'tools/none' not found", 0), 0u);
  const std::string not_executable = resolve_error((on_path / "not_executable").string());
  EXPECT_NE(not_executable.find("is not an executable file"), std::string::npos) << not_executable;
  EXPECT_NE(resolve_error("./tools").find("is not an executable file"), std::string::npos);  // a directory
}

// ---------------------------------------------------------------------------------------------------------
// The roles' argv.

TEST(LaunchPlan, CommonArgumentsComeInTheDocumentedOrder) {
  CommonArguments common;
  common.configs = {"a.yaml", "b.yaml"};
  common.overrides = {"x=1", "y=[1, 2]"};
  common.trials = 4;
  common.domain = 7;
  common.robot_id = 3;
  common.run_directory = "runs/r";
  common.log_level = "debug";
  EXPECT_EQ(common_arguments(common, "servo"),
            (std::vector<std::string>{"--config", "a.yaml",      "--config",   "b.yaml", "--set",
                                      "x=1",      "--set",       "y=[1, 2]",   "--set",  "experiment.trials=4",
                                      "--domain", "7",           "--robot-id", "3",      "--run-dir",
                                      "runs/r",   "--log-level", "debug",      "--role", "servo"}));
}

TEST(LaunchPlan, DefaultsAreDomainZeroRobotZeroAndInfo) {
  CommonArguments common;
  common.run_directory = "d";
  EXPECT_EQ(common_arguments(common, "plant"),
            (std::vector<std::string>{"--domain", "0", "--robot-id", "0", "--run-dir", "d", "--log-level", "info",
                                      "--role", "plant"}));
}

TEST(LaunchPlan, ArgvIsTheCommandItsArgsThenTheCommonArguments) {
  TempDir dir;
  const fs::path tool = dir.write("tool", "#!/bin/sh\n", true);
  const Deployment deployment = parse_deployment(
      "roles:\n  one: {command: tool, args: [-v, 'two words'], finishes_run: true}\n  two: {command: ./tool, required: "
      "false}\n",
      "d.yaml", dir.path());
  SearchPaths search;
  search.self_directory = dir.path();
  CommonArguments common;
  common.run_directory = "out";
  const auto plans = plan_roles(deployment, search, common);
  ASSERT_EQ(plans.size(), 2u);
  EXPECT_EQ(plans[0].name, "one");
  EXPECT_EQ(plans[0].command, tool);
  EXPECT_EQ(plans[0].argv, (std::vector<std::string>{tool.string(), "-v", "two words", "--domain", "0", "--robot-id",
                                                     "0", "--run-dir", "out", "--log-level", "info", "--role", "one"}));
  EXPECT_TRUE(plans[0].finishes_run);
  EXPECT_TRUE(plans[0].required);
  EXPECT_EQ(plans[1].argv.front(), tool.string());
  EXPECT_EQ(plans[1].argv.back(), "two");
  EXPECT_FALSE(plans[1].required);
}

TEST(LaunchPlan, ShellQuotingKeepsEveryWordIntact) {
  EXPECT_EQ(shell_quote("/opt/mrlc/bin/mrlc_servo"), "/opt/mrlc/bin/mrlc_servo");
  EXPECT_EQ(shell_quote("experiment.trials=5"), "experiment.trials=5");
  EXPECT_EQ(shell_quote("y=[1, 2]"), "'y=[1, 2]'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote(""), "''");
  EXPECT_EQ(shell_quote("$HOME;rm"), "'$HOME;rm'");
}

TEST(LaunchPlan, ANetworkNamespaceRunsTheCommandThroughIpNetnsExec) {
  HostPrograms programs;
  programs.ip = "/usr/sbin/ip";
  EXPECT_EQ(host_prefix("netns:mrlc-a", programs),
            (std::vector<std::string>{"/usr/sbin/ip", "netns", "exec", "mrlc-a"}));
  EXPECT_EQ(
      host_command("netns:mrlc-a", {"/b/mrlc_plant", "--role", "plant"}, {"MRLC_DDS_TRANSPORT=udp"}, "/w", programs),
      (std::vector<std::string>{"/usr/sbin/ip", "netns", "exec", "mrlc-a", "/b/mrlc_plant", "--role", "plant"}));
  EXPECT_EQ(host_command("local", {"/b/mrlc_plant", "--role", "plant"}, {"MRLC_DDS_TRANSPORT=udp"}, "/w", programs),
            (std::vector<std::string>{"/b/mrlc_plant", "--role", "plant"}));
}

TEST(LaunchPlan, AnSshHostGetsOneQuotedRemoteCommandWithTheEnvironmentAndTheWorkingDirectory) {
  HostPrograms programs;
  programs.ssh = "/usr/bin/ssh";
  EXPECT_EQ(
      host_command("robot@10.0.0.5", {"/b/mrlc_servo", "--set", "y=[1, 2]", "--run-dir", "runs/x"},
                   {"MRLC_DDS_TRANSPORT=udp", "MRLC_DDS_DISCOVERY_SERVER=10.0.0.1:11811"}, "/home/me/mrlc dir",
                   programs),
      (std::vector<std::string>{"/usr/bin/ssh", "-o", "BatchMode=yes", "-tt", "--", "robot@10.0.0.5",
                                "cd '/home/me/mrlc dir' && exec env MRLC_DDS_TRANSPORT=udp "
                                "MRLC_DDS_DISCOVERY_SERVER=10.0.0.1:11811 /b/mrlc_servo --set 'y=[1, 2]' --run-dir "
                                "runs/x"}));
  EXPECT_EQ(host_command("ssh:pc2", {"/b/x"}, {}, "", programs),
            (std::vector<std::string>{"/usr/bin/ssh", "-o", "BatchMode=yes", "-tt", "--", "pc2", "exec /b/x"}));
}

TEST(LaunchPlan, TransportIsUdpWhenTheRolesAreOnSeveralHosts) {
  EXPECT_EQ(effective_transport(parse("roles:\n  a: {command: x}\n  b: {command: x, host: local}\n")),
            TransportMode::kBuiltin);
  EXPECT_EQ(
      effective_transport(parse("roles:\n  a: {command: x, host: 'netns:a'}\n  b: {command: x, host: 'netns:a'}\n")),
      TransportMode::kBuiltin);
  EXPECT_EQ(effective_transport(parse("roles:\n  a: {command: x}\n  b: {command: x, host: 'netns:b'}\n")),
            TransportMode::kUdp);
  EXPECT_EQ(effective_transport(parse("transport: builtin\nroles:\n  a: {command: x}\n  b: {command: x, host: pc}\n")),
            TransportMode::kBuiltin);
  EXPECT_EQ(effective_transport(parse("transport: udp\nroles:\n  a: {command: x}\n")), TransportMode::kUdp);
  EXPECT_EQ(role_environment(parse("roles:\n  a: {command: x}\n")), std::vector<std::string>{"MRLC_DDS_NETWORK=host"});
  EXPECT_EQ(
      role_environment(parse("discovery: {mode: server, server: '127.0.0.1:11811'}\nroles:\n  a: {command: x}\n  b: "
                             "{command: x, host: pc}\n")),
      (std::vector<std::string>{"MRLC_DDS_TRANSPORT=udp", "MRLC_DDS_DISCOVERY_SERVER=127.0.0.1:11811"}));
}

TEST(LaunchPlan, TheDiscoveryServerComesFirstOnItsHostAndTheRolesGetItsAddress) {
  TempDir dir;
  const fs::path tool = dir.write("tool", "#!/bin/sh\n", true);
  const fs::path server = dir.write("mrlc_discovery_server", "#!/bin/sh\n", true);
  const Deployment deployment = parse_deployment(
      "discovery: {mode: server, server: '10.9.0.3:11811', host: 'netns:c'}\n"
      "security: none\n"
      "roles:\n  one: {command: tool, host: 'netns:a', finishes_run: true}\n  two: {command: tool, host: pc2}\n",
      "d.yaml", dir.path());
  SearchPaths search;
  search.self_directory = dir.path();
  search.path_variable = dir.path().string();  // no ip or ssh here: their names are taken as they are
  CommonArguments common;
  common.run_directory = "out";
  common.working_directory = "/w";
  const auto plans = plan_roles(deployment, search, common);
  ASSERT_EQ(plans.size(), 3u);
  EXPECT_EQ(plans[0].name, "discovery_server");
  EXPECT_EQ(plans[0].command, server);
  const std::string ip = HostPrograms::find(search).ip;
  EXPECT_EQ(plans[0].argv, (std::vector<std::string>{ip, "netns", "exec", "c", server.string(), "-i", "0", "-l",
                                                     "10.9.0.3", "-p", "11811"}));
  EXPECT_TRUE(plans[0].required);
  EXPECT_FALSE(plans[0].finishes_run);
  EXPECT_TRUE(plans[0].environment.empty());
  EXPECT_EQ(plans[1].argv.front(), ip);
  EXPECT_EQ(plans[1].argv[4], tool.string());
  EXPECT_EQ(plans[1].environment,
            (std::vector<std::string>{"MRLC_DDS_TRANSPORT=udp", "MRLC_DDS_DISCOVERY_SERVER=10.9.0.3:11811"}));
  EXPECT_TRUE(plans[2].environment.empty());  // ssh: in the remote command
  EXPECT_NE(plans[2].argv.back().find("exec env MRLC_DDS_TRANSPORT=udp MRLC_DDS_DISCOVERY_SERVER=10.9.0.3:11811 " +
                                      tool.string()),
            std::string::npos)
      << plans[2].argv.back();
  EXPECT_EQ(plans[2].argv.back().rfind("cd /w && ", 0), 0u);

  // start_server: false -- the roles are clients of a server someone else runs.
  const Deployment external = parse_deployment(
      "discovery: {mode: server, server: '10.9.0.3:11811', start_server: false}\nroles:\n  one: {command: tool}\n",
      "d.yaml", dir.path());
  const auto external_plans = plan_roles(external, search, common);
  ASSERT_EQ(external_plans.size(), 1u);
  EXPECT_EQ(external_plans[0].environment,
            (std::vector<std::string>{"MRLC_DDS_NETWORK=host", "MRLC_DDS_DISCOVERY_SERVER=10.9.0.3:11811"}));
}

TEST(LaunchPlan, AMissingDiscoveryServerProgramIsRefusedWithItsPackage) {
  TempDir dir;
  dir.write("tool", "#!/bin/sh\n", true);
  const Deployment deployment = parse_deployment(
      "discovery: {mode: server, server: '127.0.0.1:11811'}\nroles:\n  one: {command: tool}\n", "d.yaml", dir.path());
  SearchPaths search;
  search.self_directory = dir.path();
  search.path_variable = (dir.path() / "none").string();
  try {
    plan_roles(deployment, search, CommonArguments{});
    FAIL() << "no error";
  } catch (const DeploymentError& e) {
    EXPECT_EQ(e.key_path(), "discovery.command");
    EXPECT_EQ(
        e.reason().rfind("the discovery server: role discovery_server: command 'mrlc_discovery_server' not found", 0),
        0u)
        << e.reason();
  }
}

TEST(LaunchProcess, TheEnvironmentIsAddedToTheLaunchersOwn) {
  setenv("MRLC_LAUNCH_TEST_KEEP", "kept", 1);
  setenv("MRLC_LAUNCH_TEST_REPLACE", "old", 1);
  const auto env = merged_environment({"MRLC_LAUNCH_TEST_REPLACE=new", "MRLC_LAUNCH_TEST_ADD=x"});
  auto count = [&](const std::string& assignment) { return std::count(env.begin(), env.end(), assignment); };
  EXPECT_EQ(count("MRLC_LAUNCH_TEST_KEEP=kept"), 1);
  EXPECT_EQ(count("MRLC_LAUNCH_TEST_REPLACE=new"), 1);
  EXPECT_EQ(count("MRLC_LAUNCH_TEST_REPLACE=old"), 0);
  EXPECT_EQ(count("MRLC_LAUNCH_TEST_ADD=x"), 1);

  TempDir dir;
  const fs::path out = dir.path() / "env.out";
  std::string error, exec_error;
  const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ASSERT_GE(fd, 0);
  const pid_t pid = spawn_process({"/bin/sh", "-c", "echo \"$MRLC_LAUNCH_TEST_REPLACE $MRLC_LAUNCH_TEST_ADD\""}, fd, -1,
                                  error, exec_error, {"MRLC_LAUNCH_TEST_REPLACE=new", "MRLC_LAUNCH_TEST_ADD=x"});
  ::close(fd);
  ASSERT_GT(pid, 0) << error;
  int status = 0;
  waitpid(pid, &status, 0);
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "new x");
}

// ---------------------------------------------------------------------------------------------------------
// Output lines.

struct Captured {
  std::vector<std::pair<Stream, std::string>> lines;
  LineSink sink() {
    return [this](Stream stream, const std::string& text) { lines.emplace_back(stream, text); };
  }
};

TEST(LaunchOutput, LinesArePrefixedWithTheRole) {
  EXPECT_EQ(format_line("servo", Stream::kOut, "hello"), "[servo] hello\n");
  EXPECT_EQ(format_line("servo", Stream::kErr, "oops"), "[servo] oops\n");
  EXPECT_EQ(format_line("servo", Stream::kOut, ""), "[servo] \n");
}

TEST(LaunchOutput, TableLinesOnStdoutAreBareWithoutTheMarker) {
  EXPECT_EQ(format_line("logger", Stream::kOut, "|table| trial | w_inf"), "trial | w_inf\n");
  EXPECT_EQ(format_line("logger", Stream::kOut, "|table| "), "\n");
  EXPECT_EQ(format_line("logger", Stream::kErr, "|table| trial"), "[logger] |table| trial\n");  // stdout only
  EXPECT_EQ(format_line("logger", Stream::kOut, "|table|trial"), "[logger] |table|trial\n");  // the space is part of it
  EXPECT_EQ(format_line("logger", Stream::kOut, " |table| trial"), "[logger]  |table| trial\n");
}

TEST(LaunchOutput, SplitsChunksIntoLinesAndPrintsAPartialLastLineAtTheEnd) {
  Captured captured;
  LineSplitter splitter("plant", Stream::kOut, captured.sink());
  splitter.feed("a\nb", 3);
  ASSERT_EQ(captured.lines.size(), 1u);
  splitter.feed("c\n\n|table| row\nrest", 19);
  splitter.finish();
  splitter.finish();  // twice: nothing more
  const std::vector<std::pair<Stream, std::string>> expected = {{Stream::kOut, "[plant] a\n"},
                                                                {Stream::kOut, "[plant] bc\n"},
                                                                {Stream::kOut, "[plant] \n"},
                                                                {Stream::kOut, "row\n"},
                                                                {Stream::kOut, "[plant] rest\n"}};
  EXPECT_EQ(captured.lines, expected);
}

TEST(LaunchOutput, CutsOverlongLines) {
  Captured captured;
  LineSplitter splitter("x", Stream::kErr, captured.sink(), 4);
  splitter.feed("abcdefghij\n", 11);
  ASSERT_EQ(captured.lines.size(), 3u);
  EXPECT_EQ(captured.lines[0].second, "[x] abcd\n");
  EXPECT_EQ(captured.lines[1].second, "[x] efgh\n");
  EXPECT_EQ(captured.lines[2].second, "[x] ij\n");
  EXPECT_EQ(captured.lines[2].first, Stream::kErr);
}

std::string read_all(const fs::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(LaunchOutput, TheLevelOfALineIsTheOneItsLoggerWrote) {
  EXPECT_EQ(line_level("[12:00:00.123] [info] trial 0: reset"), spdlog::level::info);
  EXPECT_EQ(line_level("[23:59:59.999] [warning] late"), spdlog::level::warn);
  EXPECT_EQ(line_level("[00:00:00.000] [warn] late"), spdlog::level::warn);
  EXPECT_EQ(line_level("[00:00:00.000] [error] x"), spdlog::level::err);
  EXPECT_EQ(line_level("[00:00:00.000] [critical] x"), spdlog::level::critical);
  EXPECT_EQ(line_level("[00:00:00.000] [debug] x"), spdlog::level::debug);
  EXPECT_EQ(line_level("[00:00:00.000] [trace] x"), spdlog::level::trace);
  EXPECT_EQ(line_level("[00:00:00.000] [info] "), spdlog::level::info);
  // No log line: printed whatever the level.
  EXPECT_EQ(line_level("trial 0: reset"), std::nullopt);
  EXPECT_EQ(line_level("[00:00:00] [info] no milliseconds"), std::nullopt);
  EXPECT_EQ(line_level("[0a:00:00.000] [info] x"), std::nullopt);
  EXPECT_EQ(line_level("[00:00:00.000] [notice] x"), std::nullopt);
  EXPECT_EQ(line_level("[00:00:00.000] [info x"), std::nullopt);
  EXPECT_EQ(line_level("[00:00:00.000]  [info] x"), std::nullopt);
  EXPECT_EQ(line_level(""), std::nullopt);
}

TEST(LaunchOutput, ARoleWithALogFilePrintsOnlyTheTableWarningsErrorsAndLinesThatAreNoLogLine) {
  TempDir dir;
  Captured captured;
  RoleOutput output("plant", captured.sink(), spdlog::level::warn);
  output.open_file(dir.path() / "plant.log");
  output.line(Stream::kOut, "[12:00:00.001] [info] trial 0: reset");
  output.line(Stream::kErr, "[12:00:00.002] [debug] detail\r");
  output.line(Stream::kErr, "[12:00:00.003] [warning] late");
  output.line(Stream::kOut, "[12:00:00.004] [error] broken");
  output.line(Stream::kOut, "|table| trial 0 | 1.5e-3");
  output.line(Stream::kErr, "terminate called after throwing an instance of 'std::runtime_error'");
  const std::vector<std::pair<Stream, std::string>> printed = {
      {Stream::kErr, "[plant] [12:00:00.003] [warning] late\n"},
      {Stream::kOut, "[plant] [12:00:00.004] [error] broken\n"},
      {Stream::kOut, "trial 0 | 1.5e-3\n"},
      {Stream::kErr, "[plant] terminate called after throwing an instance of 'std::runtime_error'\n"}};
  EXPECT_EQ(captured.lines, printed);
  EXPECT_EQ(read_all(dir.path() / "plant.log"),
            "[12:00:00.001] [info] trial 0: reset\n[12:00:00.002] [debug] detail\n[12:00:00.003] [warning] late\n"
            "[12:00:00.004] [error] broken\ntrial 0 | 1.5e-3\n"
            "terminate called after throwing an instance of 'std::runtime_error'\n");
  // A second launch (--resume) appends.
  RoleOutput again("plant", captured.sink(), spdlog::level::warn);
  again.open_file(dir.path() / "plant.log");
  again.line(Stream::kOut, "[12:00:01.000] [info] trial 1: reset");
  EXPECT_EQ(read_all(dir.path() / "plant.log").substr(0, 37), "[12:00:00.001] [info] trial 0: reset\n");
  EXPECT_NE(read_all(dir.path() / "plant.log").find("trial 0 | 1.5e-3\n"), std::string::npos);
  EXPECT_EQ(read_all(dir.path() / "plant.log").rfind("[12:00:01.000] [info] trial 1: reset\n"),
            read_all(dir.path() / "plant.log").size() - 37);
}

TEST(LaunchOutput, WithoutALogFileEveryLineIsPrinted) {
  TempDir dir;
  Captured captured;
  RoleOutput unfiled("servo", captured.sink(), spdlog::level::warn);
  unfiled.line(Stream::kOut, "[12:00:00.001] [info] ready");
  RoleOutput unwritable("servo", captured.sink(), spdlog::level::warn);
  fs::create_directories(dir.path() / "servo.log");  // a directory where the file should be
  unwritable.open_file(dir.path() / "servo.log");
  unwritable.line(Stream::kOut, "[12:00:00.002] [info] ready");
  const std::vector<std::pair<Stream, std::string>> printed = {{Stream::kOut, "[servo] [12:00:00.001] [info] ready\n"},
                                                               {Stream::kOut, "[servo] [12:00:00.002] [info] ready\n"}};
  EXPECT_EQ(captured.lines, printed);
}

TEST(LaunchOutput, ALogFileThatCannotBeWrittenAnyMoreHandsEveryLineToTheTerminal) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  Captured captured;
  RoleOutput output("learner", captured.sink(), spdlog::level::warn);
  output.open_file("/dev/full");  // every write: ENOSPC, like a full disk
  output.line(Stream::kOut, "[12:00:00.001] [info] trial 0 complete");
  output.line(Stream::kOut, "[12:00:00.002] [info] trial 1 complete");
  const std::vector<std::pair<Stream, std::string>> printed = {
      {Stream::kOut, "[learner] [12:00:00.001] [info] trial 0 complete\n"},
      {Stream::kOut, "[learner] [12:00:00.002] [info] trial 1 complete\n"}};
  EXPECT_EQ(captured.lines, printed);
}

// ---------------------------------------------------------------------------------------------------------
// launch.yaml.

TEST(LaunchRecord, TimesAreUtcIso8601WithMilliseconds) {
  const WallTime time = std::chrono::system_clock::time_point(std::chrono::milliseconds(1797063300123LL));
  EXPECT_EQ(iso_utc(time), "2026-12-12T08:15:00.123Z");
}

TEST(LaunchRecord, StatusTextAndCleanEnds) {
  RoleRun role;
  EXPECT_EQ(status_text(role), "not started");
  EXPECT_TRUE(ended_cleanly(role, Outcome::kComplete));
  role.started = role.running = true;
  EXPECT_EQ(status_text(role), "running");
  EXPECT_FALSE(ended_cleanly(role, Outcome::kComplete));
  role.running = false;
  role.exit_status = 3;
  EXPECT_EQ(status_text(role), "exit status 3");
  EXPECT_FALSE(ended_cleanly(role, Outcome::kComplete));
  role.exit_status = 0;
  EXPECT_TRUE(ended_cleanly(role, Outcome::kComplete));
  role.exit_status.reset();
  role.signal = SIGKILL;
  EXPECT_EQ(status_text(role), "killed by signal 9 (SIGKILL)");
  role.stopped_by_launcher = role.term_sent = role.kill_sent = true;
  EXPECT_FALSE(ended_cleanly(role, Outcome::kComplete));  // SIGKILL after the stop timeout
  role.kill_sent = false;
  role.signal = SIGTERM;
  EXPECT_TRUE(ended_cleanly(role, Outcome::kComplete));  // our SIGTERM
  role.stopped_by_launcher = false;
  EXPECT_FALSE(ended_cleanly(role, Outcome::kComplete));  // someone else's SIGTERM
  role.stopped_by_launcher = true;
  role.signal = SIGINT;
  EXPECT_FALSE(ended_cleanly(role, Outcome::kComplete));
  EXPECT_TRUE(ended_cleanly(role, Outcome::kInterrupted));  // a terminal Ctrl-C reaches every role
}

TEST(LaunchRecord, NamesEveryRoleItsProcessAndTheOutcome) {
  LaunchInfo info;
  info.version = "9.9.9";
  info.deployment = "/d/local.yaml";
  info.command_line = {"mrlc_launch", "--trials", "3"};
  info.run_directory = "runs/x";
  RunState state;
  state.outcome = Outcome::kFailed;
  state.reason = "role servo died: exit status 3 at 2026-12-12T08:15:00.123Z";
  state.exit_status = 1;
  state.ended = std::chrono::system_clock::now();
  std::vector<RoleRun> roles(2);
  roles[0].plan.name = "servo";
  roles[0].plan.command = "/bin/servo";
  roles[0].plan.argv = {"/bin/servo", "--role", "servo"};
  roles[0].plan.host = "local";
  roles[0].started = true;
  roles[0].pid = 1234;
  roles[0].exit_status = 3;
  roles[1].plan.name = "plant";
  roles[1].plan.command = "/bin/plant";
  roles[1].started = true;
  roles[1].pid = 1235;
  roles[1].signal = SIGTERM;
  roles[1].stopped_by_launcher = true;

  const YAML::Node record = YAML::Load(format_launch_record(info, state, roles));
  EXPECT_EQ(record["launcher"]["version"].as<std::string>(), "9.9.9");
  EXPECT_EQ(record["deployment"].as<std::string>(), "/d/local.yaml");
  EXPECT_EQ(record["command_line"].as<std::vector<std::string>>(), info.command_line);
  EXPECT_EQ(record["outcome"].as<std::string>(), "failed");
  EXPECT_EQ(record["reason"].as<std::string>(), state.reason);
  EXPECT_EQ(record["exit_status"].as<int>(), 1);
  const YAML::Node servo = record["roles"]["servo"];
  EXPECT_EQ(servo["command"].as<std::string>(), "/bin/servo");
  EXPECT_EQ(servo["argv"].as<std::vector<std::string>>(), roles[0].plan.argv);
  EXPECT_EQ(servo["host"].as<std::string>(), "local");
  EXPECT_EQ(servo["pid"].as<int>(), 1234);
  EXPECT_EQ(servo["exit_status"].as<int>(), 3);
  EXPECT_TRUE(servo["signal"].IsNull());
  EXPECT_EQ(servo["stopped_by"].as<std::string>(), "self");
  EXPECT_EQ(servo["started"].as<std::string>().size(), std::string("2026-12-12T08:15:00.123Z").size());
  const YAML::Node plant = record["roles"]["plant"];
  EXPECT_EQ(plant["signal"].as<int>(), SIGTERM);
  EXPECT_EQ(plant["status"].as<std::string>(), "killed by signal 15 (SIGTERM)");
  EXPECT_EQ(plant["stopped_by"].as<std::string>(), "launcher");
}

TEST(LaunchRecord, WritesAtomically) {
  TempDir dir;
  const fs::path file = dir.path() / "launch.yaml";
  write_file_atomically(file, "a: 1\n");
  write_file_atomically(file, "a: 2\n");
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "a: 2\n");
  EXPECT_FALSE(fs::exists(dir.path() / "launch.yaml.tmp"));
}

// ---------------------------------------------------------------------------------------------------------
// The supervisor, on /bin/sh one-liners (each test runs in its own process under ctest).

RolePlan shell_role(const std::string& name, const std::string& script, bool finishes_run = false,
                    bool required = true) {
  RolePlan plan;
  plan.name = name;
  plan.command = "/bin/sh";
  plan.argv = {"/bin/sh", "-c", script};
  plan.host = "local";
  plan.finishes_run = finishes_run;
  plan.required = required;
  return plan;
}

bool contains(const Captured& captured, Stream stream, const std::string& text) {
  for (const auto& line : captured.lines)
    if (line.first == stream && line.second == text) return true;
  return false;
}

TEST(LaunchSupervisor, WithALogDirectoryEachRolesLinesGoToItsFileAndTheInfoOnesAreNotPrinted) {
  SignalChannel signals;
  Captured captured;
  TempDir dir;
  SupervisorOptions options;
  options.log_directory = dir.path();
  options.print_level = spdlog::level::warn;
  Supervisor supervisor({shell_role("logger",
                                    "echo '[12:00:00.001] [info] recording'; echo '|table| row 0'; "
                                    "echo '[12:00:00.002] [error] oops' >&2",
                                    true)},
                        options, signals, captured.sink());
  EXPECT_EQ(supervisor.run(), 0);
  const std::vector<std::pair<Stream, std::string>> printed_out = {{Stream::kOut, "row 0\n"}};
  std::vector<std::pair<Stream, std::string>> out;
  for (const auto& line : captured.lines)
    if (line.first == Stream::kOut) out.push_back(line);
  EXPECT_EQ(out, printed_out);
  EXPECT_TRUE(contains(captured, Stream::kErr, "[logger] [12:00:00.002] [error] oops\n"));
  const std::string file = read_all(dir.path() / "logger.log");
  EXPECT_NE(file.find("[12:00:00.001] [info] recording\n"), std::string::npos);
  EXPECT_NE(file.find("row 0\n"), std::string::npos);
  EXPECT_NE(file.find("[12:00:00.002] [error] oops\n"), std::string::npos);
}

TEST(LaunchSupervisor, CompletesWhenEveryFinishingRoleExitsZeroAndStopsTheOthers) {
  SignalChannel signals;
  Captured captured;
  TempDir dir;
  SupervisorOptions options;
  options.record_path = dir.path() / "launch.yaml";
  Supervisor supervisor({shell_role("logger", "echo hello; echo '|table| row 0'; echo warn >&2; sleep 0.2", true),
                         shell_role("learner", "sleep 0.3; printf partial", true),
                         shell_role("servo", "trap 'exit 0' TERM; while :; do sleep 0.05; done")},
                        options, signals, captured.sink());
  EXPECT_EQ(supervisor.run(), 0);
  EXPECT_EQ(supervisor.state().outcome, Outcome::kComplete);
  EXPECT_TRUE(contains(captured, Stream::kOut, "[logger] hello\n"));
  EXPECT_TRUE(contains(captured, Stream::kOut, "row 0\n"));
  EXPECT_TRUE(contains(captured, Stream::kErr, "[logger] warn\n"));
  EXPECT_TRUE(contains(captured, Stream::kOut, "[learner] partial\n"));
  const auto& roles = supervisor.roles();
  EXPECT_FALSE(roles[0].stopped_by_launcher);
  EXPECT_FALSE(roles[1].stopped_by_launcher);
  EXPECT_TRUE(roles[2].stopped_by_launcher);
  EXPECT_EQ(roles[2].exit_status, 0);
  const YAML::Node record = YAML::LoadFile(options.record_path.string());
  EXPECT_EQ(record["outcome"].as<std::string>(), "complete");
  EXPECT_EQ(record["roles"]["servo"]["stopped_by"].as<std::string>(), "launcher");
}

TEST(LaunchSupervisor, ARequiredRoleEndingEarlyFailsTheRun) {
  SignalChannel signals;
  Captured captured;
  SupervisorOptions options;
  Supervisor supervisor({shell_role("logger", "trap 'exit 0' TERM; while :; do sleep 0.05; done", true),
                         shell_role("servo", "sleep 0.2; exit 3")},
                        options, signals, captured.sink());
  EXPECT_EQ(supervisor.run(), 1);
  EXPECT_EQ(supervisor.state().outcome, Outcome::kFailed);
  EXPECT_EQ(supervisor.state().reason.rfind("role servo died: exit status 3 at ", 0), 0u) << supervisor.state().reason;
  EXPECT_EQ(supervisor.roles()[1].exit_status, 3);
  EXPECT_FALSE(supervisor.roles()[1].stopped_by_launcher);
  EXPECT_TRUE(supervisor.roles()[0].term_sent);
}

TEST(LaunchSupervisor, ANonRequiredRoleMayDieButTheExitStatusSaysSo) {
  SignalChannel signals;
  Captured captured;
  SupervisorOptions options;
  Supervisor supervisor({shell_role("logger", "sleep 0.4", true), shell_role("viewer", "exit 5", false, false)},
                        options, signals, captured.sink());
  EXPECT_EQ(supervisor.run(), 1);
  EXPECT_EQ(supervisor.state().outcome, Outcome::kComplete);
  ASSERT_EQ(supervisor.state().problems.size(), 1u);
  EXPECT_NE(supervisor.state().problems[0].find("role viewer (not required) died: exit status 5"), std::string::npos);
}

TEST(LaunchSupervisor, AFinishingRoleExitingNonZeroFailsTheRunEvenIfNotRequired) {
  SignalChannel signals;
  Captured captured;
  SupervisorOptions options;
  Supervisor supervisor({shell_role("logger", "exit 4", true, false),
                         shell_role("servo", "trap 'exit 0' TERM; while :; do sleep 0.05; done")},
                        options, signals, captured.sink());
  EXPECT_EQ(supervisor.run(), 1);
  EXPECT_EQ(supervisor.state().outcome, Outcome::kFailed);
}

TEST(LaunchSupervisor, ARoleIgnoringSigtermIsKilledAfterTheStopTimeout) {
  SignalChannel signals;
  Captured captured;
  SupervisorOptions options;
  options.stop_timeout_s = 0.5;
  // The logger lingers so that the stubborn role has set its trap before it is told to stop.
  Supervisor supervisor({shell_role("logger", "sleep 0.3; exit 0", true),
                         shell_role("stubborn", "trap '' TERM; while :; do sleep 0.05; done")},
                        options, signals, captured.sink());
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(supervisor.run(), 1);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(elapsed, 0.5);
  EXPECT_LT(elapsed, 3.0);
  EXPECT_EQ(supervisor.state().outcome, Outcome::kComplete);
  EXPECT_EQ(supervisor.roles()[1].signal, SIGKILL);
  EXPECT_TRUE(supervisor.roles()[1].kill_sent);
}

TEST(LaunchSupervisor, ACommandThatCannotBeExecutedFailsTheRun) {
  SignalChannel signals;
  Captured captured;
  SupervisorOptions options;
  RolePlan plan = shell_role("servo", "");
  plan.command = "/nonexistent/mrlc_servo";
  plan.argv = {plan.command.string()};
  Supervisor supervisor({plan}, options, signals, captured.sink());
  EXPECT_EQ(supervisor.run(), 1);
  EXPECT_EQ(supervisor.roles()[0].exit_status, 127);
  EXPECT_NE(supervisor.roles()[0].start_error.find("cannot execute"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------------------
// Fast DDS shared memory (shm.h), in a directory of the test's own standing for /dev/shm.

bool file_exists(const fs::path& path) {
  std::error_code error;
  return fs::exists(fs::symlink_status(path, error));
}

TEST(LaunchShm, AParticipantSegmentIsFastrtpsAndHexDigitsOnly) {
  EXPECT_TRUE(is_participant_segment("fastrtps_1873df6c57639919"));
  EXPECT_TRUE(is_participant_segment("fastrtps_0"));
  EXPECT_FALSE(is_participant_segment("fastrtps_"));
  EXPECT_FALSE(is_participant_segment("fastrtps_port7410"));
  EXPECT_FALSE(is_participant_segment("fastrtps_1873df6c57639919_el"));
  EXPECT_FALSE(is_participant_segment("sem.fastrtps_port7410_mutex"));
  EXPECT_FALSE(is_participant_segment("fastrtps_1873DF6C"));
  EXPECT_FALSE(is_participant_segment("fastrtps_../x"));
  EXPECT_FALSE(is_participant_segment("fast_datasharing_01"));
}

TEST(LaunchShm, AProcessHoldsTheLocksOfItsOwnSegmentsOnly) {
  TempDir dir;
  const fs::path shm = dir.path() / "shm";
  const fs::path fd = dir.path() / "fd";
  fs::create_directories(fd);
  // What /proc/<pid>/fd of a participant looks like (its segments are mapped, not held: not in fd).
  const std::vector<std::pair<std::string, fs::path>> links = {
      {"3", shm / "fastrtps_1873df6c57639919_el"},  // its own lock
      {"4", shm / "fastrtps_port7410_el"},          // a port it listens on: shared
      {"5", shm / "sem.fastrtps_port7410_mutex"},
      {"6", shm / "fastrtps_0c57cecf6b9d2c8d"},  // a segment, not a lock
      {"7", dir.path() / "elsewhere" / "fastrtps_aa_el"},
      {"8", "socket:[12345]"},
      {"9", shm / "fastrtps_1873df6c57639919_el"},  // the same lock twice
      {"10", shm / "fastrtps_00ff_el"},
  };
  for (const auto& [name, target] : links) fs::create_symlink(target, fd / name);
  EXPECT_EQ(held_segments(fd, shm), (std::vector<std::string>{"fastrtps_00ff", "fastrtps_1873df6c57639919"}));
  EXPECT_EQ(held_segments(fd, shm.string() + "/"),
            (std::vector<std::string>{"fastrtps_00ff", "fastrtps_1873df6c57639919"}));
  EXPECT_TRUE(held_segments(dir.path() / "no_such_process", shm).empty());
}

TEST(LaunchShm, RemovesOnlyDeadParticipantSegments) {
  TempDir dir;
  for (const char* name : {"fastrtps_0dead", "fastrtps_0dead_el", "fastrtps_0a11fe", "fastrtps_0a11fe_el",
                           "fastrtps_port7410", "fastrtps_port7410_el", "fastrtps_0c0c"})
    dir.write(name, "");
  // A live owner: an exclusive lock on another open file description (as a participant holds it).
  const int live = open((dir.path() / "fastrtps_0a11fe_el").c_str(), O_RDONLY | O_CLOEXEC);
  ASSERT_GE(live, 0);
  ASSERT_EQ(flock(live, LOCK_EX | LOCK_NB), 0);
  const SegmentRemoval removal = remove_dead_segments(
      {"fastrtps_0dead", "fastrtps_0a11fe", "fastrtps_port7410", "fastrtps_0b0e", "fastrtps_0c0c"}, dir.path());
  close(live);
  EXPECT_EQ(removal.removed, (std::vector<std::string>{"fastrtps_0dead", "fastrtps_0dead_el", "fastrtps_0c0c"}));
  EXPECT_EQ(removal.kept, (std::vector<std::string>{"fastrtps_0a11fe: a live process holds its lock",
                                                    "fastrtps_port7410: not a Fast DDS participant segment"}));
  EXPECT_FALSE(file_exists(dir.path() / "fastrtps_0dead"));
  EXPECT_FALSE(file_exists(dir.path() / "fastrtps_0dead_el"));
  EXPECT_FALSE(file_exists(dir.path() / "fastrtps_0c0c"));
  for (const char* name : {"fastrtps_0a11fe", "fastrtps_0a11fe_el", "fastrtps_port7410", "fastrtps_port7410_el"})
    EXPECT_TRUE(file_exists(dir.path() / name)) << name;
}

// A role that acts as a participant: creates its segment and lock in dir, holds the lock (and a port's), then
// runs end (e.g. kill -KILL $$). The files of another program (fastrtps_0be1_*) are there from the start.
struct ShmRoleFixture {
  TempDir dir;
  ShmRoleFixture() {
    for (const char* name : {"fastrtps_0be1", "fastrtps_0be1_el", "fastrtps_port7410", "fastrtps_port7410_el"})
      dir.write(name, "");
  }
  RolePlan role(const std::string& end, bool finishes_run = false, const std::string& before = "") const {
    const std::string d = dir.path().string();
    return shell_role("servo",
                      before + ": >" + d + "/fastrtps_00aa; : >" + d + "/fastrtps_00aa_el; exec 3<" + d +
                          "/fastrtps_00aa_el 4<" + d + "/fastrtps_port7410_el; flock -x -n 3 || exit 9; " + end,
                      finishes_run);
  }
  SupervisorOptions options() const {
    SupervisorOptions options;
    options.shm_directory = dir.path();
    options.watch_interval = std::chrono::milliseconds(20);
    return options;
  }
  bool has(const std::string& name) const { return file_exists(dir.path() / name); }
  bool others_intact() const {
    return has("fastrtps_0be1") && has("fastrtps_0be1_el") && has("fastrtps_port7410") && has("fastrtps_port7410_el");
  }
};

TEST(LaunchSupervisor, ARoleKilledByASignalHasItsOwnSegmentsRemovedAndNothingElse) {
  if (!fs::exists("/usr/bin/flock") && !fs::exists("/bin/flock")) GTEST_SKIP() << "no flock(1)";
  ShmRoleFixture fixture;
  SignalChannel signals;
  Captured captured;
  Supervisor supervisor({fixture.role("sleep 0.4; kill -KILL $$")}, fixture.options(), signals, captured.sink());
  EXPECT_EQ(supervisor.run(), 1);
  EXPECT_EQ(supervisor.roles()[0].signal, SIGKILL);
  EXPECT_EQ(supervisor.roles()[0].shm_segments, (std::vector<std::string>{"fastrtps_00aa"}));
  EXPECT_FALSE(fixture.has("fastrtps_00aa"));
  EXPECT_FALSE(fixture.has("fastrtps_00aa_el"));
  EXPECT_TRUE(fixture.others_intact());
}

TEST(LaunchSupervisor, ARoleIsWatchedAtTheStartupPaceFirst) {
  if (!fs::exists("/usr/bin/flock") && !fs::exists("/bin/flock")) GTEST_SKIP() << "no flock(1)";
  // Killed 0.3 s after its start, long before the first look at the normal pace: seen at the start-up pace.
  ShmRoleFixture fixture;
  SignalChannel signals;
  Captured captured;
  SupervisorOptions options = fixture.options();
  options.watch_interval = std::chrono::seconds(60);
  options.startup_watch_interval = std::chrono::milliseconds(20);
  Supervisor supervisor({fixture.role("sleep 0.3; kill -KILL $$")}, options, signals, captured.sink());
  EXPECT_EQ(supervisor.run(), 1);
  EXPECT_EQ(supervisor.roles()[0].shm_segments, (std::vector<std::string>{"fastrtps_00aa"}));
  EXPECT_FALSE(fixture.has("fastrtps_00aa"));
  EXPECT_TRUE(fixture.others_intact());
  // Without the start-up pace the only look is at its start, before the segment exists: it stays.
  ShmRoleFixture slow;
  options = slow.options();
  options.watch_interval = std::chrono::seconds(60);
  options.startup_watch_period = std::chrono::milliseconds(0);
  Supervisor unseen({slow.role("sleep 0.3; kill -KILL $$", false, "sleep 0.1; ")}, options, signals, captured.sink());
  EXPECT_EQ(unseen.run(), 1);
  EXPECT_TRUE(unseen.roles()[0].shm_segments.empty());
  EXPECT_TRUE(slow.has("fastrtps_00aa"));
}

TEST(LaunchSupervisor, KeepShmLeavesACrashedRolesSegments) {
  if (!fs::exists("/usr/bin/flock") && !fs::exists("/bin/flock")) GTEST_SKIP() << "no flock(1)";
  ShmRoleFixture fixture;
  SignalChannel signals;
  Captured captured;
  SupervisorOptions options = fixture.options();
  options.remove_crashed_shm = false;
  Supervisor supervisor({fixture.role("sleep 0.4; kill -KILL $$")}, options, signals, captured.sink());
  EXPECT_EQ(supervisor.run(), 1);
  EXPECT_EQ(supervisor.roles()[0].shm_segments, (std::vector<std::string>{"fastrtps_00aa"}));
  EXPECT_TRUE(fixture.has("fastrtps_00aa"));
  EXPECT_TRUE(fixture.has("fastrtps_00aa_el"));
  EXPECT_TRUE(fixture.others_intact());
}

TEST(LaunchSupervisor, ARoleThatExitsLeavesItsFilesToItself) {
  if (!fs::exists("/usr/bin/flock") && !fs::exists("/bin/flock")) GTEST_SKIP() << "no flock(1)";
  ShmRoleFixture fixture;
  SignalChannel signals;
  Captured captured;
  Supervisor supervisor({fixture.role("sleep 0.4; exit 0", true)}, fixture.options(), signals, captured.sink());
  EXPECT_EQ(supervisor.run(), 0);
  EXPECT_EQ(supervisor.roles()[0].shm_segments, (std::vector<std::string>{"fastrtps_00aa"}));
  EXPECT_TRUE(fixture.has("fastrtps_00aa"));  // an exit is no crash: Fast DDS removes its own at a clean end
  EXPECT_TRUE(fixture.others_intact());
}

TEST(LaunchSupervisor, ASegmentWhoseLockALiveProcessStillHoldsIsKept) {
  if (!fs::exists("/usr/bin/flock") && !fs::exists("/bin/flock")) GTEST_SKIP() << "no flock(1)";
  ShmRoleFixture fixture;
  SignalChannel signals;
  Captured captured;
  const std::string pid_file = (fixture.dir.path() / "child.pid").string();
  // A child of the role inherits the locked descriptor and outlives the role.
  Supervisor supervisor({fixture.role("sleep 5 & echo $! >" + pid_file + "; sleep 0.4; kill -KILL $$")},
                        fixture.options(), signals, captured.sink());
  EXPECT_EQ(supervisor.run(), 1);
  pid_t child = 0;
  std::ifstream(pid_file) >> child;
  ASSERT_GT(child, 0);
  EXPECT_TRUE(fixture.has("fastrtps_00aa"));
  EXPECT_TRUE(fixture.has("fastrtps_00aa_el"));
  kill(child, SIGKILL);  // the test's own grandchild, by pid
  EXPECT_TRUE(fixture.others_intact());
}

// ---------------------------------------------------------------------------------------------------------
// A stopped role (proc_state.h).

TEST(LaunchProcState, TheStateIsTheFieldAfterTheLastParenthesis) {
  EXPECT_EQ(parse_stat_state("19121 (mrlc_servo) S 19115 19115 1 0 -1 4194560 1432"), 'S');
  EXPECT_EQ(parse_stat_state("19121 (mrlc_servo) T 19115 19115"), 'T');
  EXPECT_EQ(parse_stat_state("19121 (mrlc_servo) t 19115 19115\n"), 't');
  EXPECT_EQ(parse_stat_state("7 (a (b) c) T 1 2"), 'T');  // a command name with spaces and parentheses
  EXPECT_EQ(parse_stat_state("7 (x) R (y) S 1 2"), 'S');  // ... even one that looks like the next fields
  EXPECT_EQ(parse_stat_state("7 (x) Z"), 'Z');
  EXPECT_EQ(parse_stat_state(""), std::nullopt);
  EXPECT_EQ(parse_stat_state("7 (x)"), std::nullopt);
  EXPECT_EQ(parse_stat_state("7 (x) "), std::nullopt);
  EXPECT_EQ(parse_stat_state("7 (x)T 1"), std::nullopt);
  EXPECT_EQ(parse_stat_state("7 (x) TT 1"), std::nullopt);
  EXPECT_EQ(parse_stat_state("7 (x) 1 2"), std::nullopt);
  EXPECT_EQ(parse_stat_state("(x) S 1"), std::nullopt);
  EXPECT_EQ(parse_stat_state("x7 (x) S 1"), std::nullopt);
  EXPECT_TRUE(is_stopped_state('T'));
  EXPECT_TRUE(is_stopped_state('t'));
  for (char state : {'R', 'S', 'D', 'Z', 'I', 'X'}) EXPECT_FALSE(is_stopped_state(state)) << state;
}

/// Polls process_state(pid) for up to 2 s until it satisfies stopped.
bool wait_for_state(pid_t pid, bool stopped) {
  for (int i = 0; i < 200; ++i) {
    const auto state = process_state(pid);
    if (state && is_stopped_state(*state) == stopped) return true;
    usleep(10000);
  }
  return false;
}

TEST(LaunchProcState, ReadsAStoppedAndARunningProcess) {
  EXPECT_EQ(process_state(getpid()), 'R');
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    for (;;) pause();
  }
  EXPECT_TRUE(wait_for_state(child, false));
  kill(child, SIGSTOP);
  EXPECT_TRUE(wait_for_state(child, true));
  kill(child, SIGCONT);
  EXPECT_TRUE(wait_for_state(child, false));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_EQ(process_state(child), std::nullopt);
}

/// Copies what spdlog's default logger writes while it lives.
class CapturedLog {
 public:
  CapturedLog() : previous_(spdlog::default_logger()) {
    auto logger = std::make_shared<spdlog::logger>("captured", std::make_shared<spdlog::sinks::ostream_sink_mt>(text_));
    logger->set_pattern("%v");
    logger->set_level(spdlog::level::trace);
    spdlog::set_default_logger(logger);
  }
  ~CapturedLog() { spdlog::set_default_logger(previous_); }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;
  std::string text() const { return text_.str(); }

 private:
  std::shared_ptr<spdlog::logger> previous_;
  std::ostringstream text_;
};

TEST(LaunchSupervisor, AStoppedRoleIsLoggedOnceAndItsResumeWithTheTime) {
  TempDir dir;
  const std::string pid_file = (dir.path() / "sleeper.pid").string();
  SignalChannel signals;
  Captured captured;
  SupervisorOptions options;
  options.watch_interval = std::chrono::milliseconds(20);
  std::string log;
  pid_t sleeper = 0;
  {
    CapturedLog capture;
    // The sleeper stops itself; the waker lets it run again 0.6 s later; then the sleeper finishes the run.
    Supervisor supervisor({shell_role("sleeper",
                                      "echo $$ >" + pid_file + ".tmp; mv " + pid_file + ".tmp " + pid_file +
                                          "; kill -STOP $$; sleep 0.1; exit 0",
                                      true),
                           shell_role("waker",
                                      "while [ ! -s " + pid_file +
                                          " ]; do sleep 0.02; done; sleep 0.6; kill -CONT $(cat " + pid_file + ")",
                                      false, false)},
                          options, signals, captured.sink());
    EXPECT_EQ(supervisor.run(), 0);
    sleeper = supervisor.roles()[0].pid;
    EXPECT_FALSE(supervisor.roles()[0].stopped_since);
    log = capture.text();
  }
  const std::string stopped = "role sleeper (pid " + std::to_string(sleeper) + ") is stopped (process state T";
  const auto first = log.find(stopped);
  ASSERT_NE(first, std::string::npos) << log;
  EXPECT_EQ(log.find(stopped, first + 1), std::string::npos) << "logged more than once:\n" << log;
  const auto resumed = log.find("role sleeper resumed after 0.");
  ASSERT_NE(resumed, std::string::npos) << log;
  EXPECT_GT(resumed, first);
  EXPECT_EQ(log.find("role waker resumed"), std::string::npos);
  // 0.6 s after the pid file, give or take the watch interval and the shell's start.
  const double seconds = std::stod(log.substr(resumed + std::string("role sleeper resumed after ").size()));
  EXPECT_GE(seconds, 0.4);
  EXPECT_LT(seconds, 2.0);
}

}  // namespace
