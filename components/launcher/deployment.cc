#include "deployment.h"

#include "mrlc/closest_match.h"

#include <arpa/inet.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

namespace mrlc::launch {

namespace fs = std::filesystem;

namespace {

std::string join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i == 0 ? "" : separator) + parts[i];
  return out;
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

std::string unknown_key_reason(const std::string& key, const std::vector<std::string>& known) {
  const std::string suggestion = closest_match(key, known);
  if (!suggestion.empty()) return "unknown key; did you mean " + suggestion + "?";
  return "unknown key; the keys here are " + join(known, ", ");
}

/// Letters, digits, '_', '.', '-', not starting with '-' or '.'.
bool valid_host_word(const std::string& word) {
  if (word.empty() || word[0] == '-' || word[0] == '.') return false;
  return std::all_of(word.begin(), word.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
           c == '-';
  });
}

bool valid_role_name(const std::string& name) {
  return !name.empty() &&
         std::all_of(name.begin(), name.end(), [](char c) { return (c >= 'a' && c <= 'z') || c == '_'; });
}

class Parser {
 public:
  Parser(std::string source, fs::path directory) : source_(std::move(source)), directory_(std::move(directory)) {}

  Deployment parse(const std::string& text) {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      throw DeploymentError(source_ + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1),
                            "", "YAML syntax error: " + e.msg);
    } catch (const YAML::Exception& e) {
      throw DeploymentError(source_, "", "cannot parse YAML: " + e.msg);
    }
    if (!root.IsDefined() || root.IsNull()) fail("roles", "missing key (the file is empty)");
    if (!root.IsMap()) fail("", "the top level must be a map with the key roles, got " + describe(root));
    YAML::Node roles, discovery, transport, network, security, pause_tolerance;
    bool have_roles = false, have_discovery = false, have_transport = false, have_network = false,
         have_security = false, have_pause_tolerance = false;
    for_each_key(root, "", {"roles", "discovery", "transport", "network", "security", "pause_tolerance_s"},
                 [&](const std::string& key, const std::string&, const YAML::Node& value) {
                   if (key == "roles") {
                     roles = value;
                     have_roles = true;
                   } else if (key == "discovery") {
                     discovery = value;
                     have_discovery = true;
                   } else if (key == "transport") {
                     transport = value;
                     have_transport = true;
                   } else if (key == "network") {
                     network = value;
                     have_network = true;
                   } else if (key == "pause_tolerance_s") {
                     pause_tolerance = value;
                     have_pause_tolerance = true;
                   } else {
                     security = value;
                     have_security = true;
                   }
                 });
    if (!have_roles) fail("roles", "missing key");
    if (!roles.IsMap()) fail("roles", "expected a map of roles (name: {command: ...}), got " + describe(roles));
    if (roles.size() == 0) fail("roles", "expected at least one role");

    Deployment deployment;
    deployment.file = source_;
    deployment.directory = directory_;
    for (const auto& entry : roles) {
      const std::string name = key_of(entry.first, "roles");
      const std::string path = "roles." + name;
      if (!valid_role_name(name)) fail(path, "a role name is made of the letters a-z and '_'");
      for (const auto& seen : deployment.roles)
        if (seen.name == name) fail(path, "duplicate role");
      deployment.roles.push_back(parse_role(name, entry.second, path));
    }
    if (have_discovery) deployment.discovery = parse_discovery(discovery);
    if (deployment.discovery.mode == DiscoveryMode::kServer && deployment.discovery.start_server)
      for (const auto& role : deployment.roles)
        if (role.name == kDiscoveryServerRole)
          fail("roles." + role.name,
               "this role name is taken by the discovery server that the launcher starts (discovery.start_server)");
    if (have_transport) {
      const std::string value = string_of(transport, "transport");
      if (value == "auto")
        deployment.transport = TransportMode::kAuto;
      else if (value == "builtin")
        deployment.transport = TransportMode::kBuiltin;
      else if (value == "udp")
        deployment.transport = TransportMode::kUdp;
      else
        fail("transport", "expected auto, builtin or udp, got " + describe(transport));
    }
    if (have_network) {
      const std::string value = string_of(network, "network");
      if (value == "auto")
        deployment.network = NetworkMode::kAuto;
      else if (value == "host")
        deployment.network = NetworkMode::kHost;
      else if (value == "lan")
        deployment.network = NetworkMode::kLan;
      else
        fail("network", "expected auto, host or lan, got " + describe(network));
    }
    if (have_security) deployment.security = parse_security(security);
    if (have_pause_tolerance) {
      double seconds = 0;
      if (!pause_tolerance.IsScalar() || !YAML::convert<double>::decode(pause_tolerance, seconds) ||
          !(seconds >= 1 && seconds <= 3600))
        fail("pause_tolerance_s", "expected a number of seconds from 1 to 3600, got " + describe(pause_tolerance));
      deployment.pause_tolerance_s = seconds;
    }
    return deployment;
  }

 private:
  DiscoverySpec parse_discovery(const YAML::Node& node) {
    const std::string path = "discovery";
    if (!node.IsMap()) fail(path, "expected a map with the key mode (multicast or server), got " + describe(node));
    DiscoverySpec spec;
    bool have_server = false;
    const std::vector<std::string> seen =
        for_each_key(node, path, {"mode", "server", "start_server", "host", "command"},
                     [&](const std::string& key, const std::string& key_path, const YAML::Node& value) {
                       if (key == "mode") {
                         const std::string mode = string_of(value, key_path);
                         if (mode == "multicast")
                           spec.mode = DiscoveryMode::kMulticast;
                         else if (mode == "server")
                           spec.mode = DiscoveryMode::kServer;
                         else
                           fail(key_path, "expected multicast or server, got " + describe(value));
                       } else if (key == "server") {
                         spec.server = string_of(value, key_path);
                         std::string reason;
                         if (!parse_server_address(spec.server, spec.address, spec.port, reason))
                           fail(key_path, reason);
                         have_server = true;
                       } else if (key == "start_server") {
                         spec.start_server = bool_of(value, key_path);
                       } else if (key == "command") {
                         spec.command = string_of(value, key_path);
                       } else {
                         spec.host = string_of(value, key_path);
                         Host host;
                         std::string reason;
                         if (!parse_host(spec.host, host, reason))
                           fail(key_path, "host '" + spec.host + "': " + reason);
                       }
                     });
    if (spec.mode == DiscoveryMode::kServer && !have_server)
      fail(path + ".server", "missing key: mode server needs the server's address, IPv4:port (e.g. 127.0.0.1:11811)");
    if (spec.mode == DiscoveryMode::kMulticast) {
      for (const char* key : {"server", "start_server", "host", "command"})
        if (std::find(seen.begin(), seen.end(), key) != seen.end())
          fail(path + "." + key, "only with mode: server (the mode is multicast)");
    }
    return spec;
  }

  SecuritySpec parse_security(const YAML::Node& node) {
    SecuritySpec spec;
    if (node.IsScalar() && node.Scalar() == "none") {
      spec.mode = SecurityMode::kNone;
      return spec;
    }
    if (!node.IsMap())
      fail("security",
           "expected none or a map {keystore: DIR} (deploy/keys init DIR makes one), got " + describe(node));
    for_each_key(node, "security", {"keystore"},
                 [&](const std::string&, const std::string& key_path, const YAML::Node& value) {
                   const fs::path keystore = string_of(value, key_path);
                   spec.keystore = (keystore.is_absolute() ? keystore : directory_ / keystore).lexically_normal();
                 });
    if (spec.keystore.empty()) fail("security.keystore", "missing key");
    spec.mode = SecurityMode::kKeystore;
    return spec;
  }

  RoleSpec parse_role(const std::string& name, const YAML::Node& node, const std::string& path) {
    if (!node.IsMap()) fail(path, "expected a map with the key command, got " + describe(node));
    RoleSpec role;
    role.name = name;
    const std::vector<std::string> seen =
        for_each_key(node, path, {"command", "args", "host", "finishes_run", "required"},
                     [&](const std::string& key, const std::string& key_path, const YAML::Node& value) {
                       if (key == "command") {
                         role.command = string_of(value, key_path);
                       } else if (key == "host") {
                         role.host = string_of(value, key_path);
                         Host host;
                         std::string reason;
                         if (!parse_host(role.host, host, reason))
                           fail(key_path, "role " + name + ": host '" + role.host + "': " + reason);
                       } else if (key == "args") {
                         if (!value.IsSequence())
                           fail(key_path, "expected a sequence of strings, got " + describe(value));
                         for (std::size_t i = 0; i < value.size(); ++i) {
                           const YAML::Node item = value[i];
                           const std::string item_path = key_path + "[" + std::to_string(i) + "]";
                           if (!item.IsScalar()) fail(item_path, "expected a string, got " + describe(item));
                           role.args.push_back(item.Scalar());
                         }
                       } else if (key == "finishes_run") {
                         role.finishes_run = bool_of(value, key_path);
                       } else {
                         role.required = bool_of(value, key_path);
                       }
                     });
    if (std::find(seen.begin(), seen.end(), "command") == seen.end()) fail(path + ".command", "missing key");
    return role;
  }

  /// Calls handle(key, key_path, value) for every entry of the map `node` at `path`, refusing a key not in
  /// `known` and a key given twice; returns the keys seen, in order.
  template <class Handle>
  std::vector<std::string> for_each_key(const YAML::Node& node, const std::string& path,
                                        const std::vector<std::string>& known, Handle&& handle) const {
    std::vector<std::string> seen;
    for (const auto& entry : node) {
      const std::string key = key_of(entry.first, path);
      const std::string key_path = path.empty() ? key : path + "." + key;
      if (std::find(known.begin(), known.end(), key) == known.end()) fail(key_path, unknown_key_reason(key, known));
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) fail(key_path, "duplicate key");
      seen.push_back(key);
      handle(key, key_path, entry.second);
    }
    return seen;
  }

  std::string key_of(const YAML::Node& key, const std::string& path) const {
    if (!key.IsScalar()) fail(path, "a key must be a plain name, not " + describe(key));
    return key.Scalar();
  }

  std::string string_of(const YAML::Node& value, const std::string& path) const {
    if (!value.IsScalar()) fail(path, "expected a string, got " + describe(value));
    if (value.Scalar().empty()) fail(path, "expected a non-empty string");
    return value.Scalar();
  }

  bool bool_of(const YAML::Node& value, const std::string& path) const {
    if (value.IsScalar() && value.Tag() != "!") {
      const std::string& text = value.Scalar();
      if (text == "true" || text == "True" || text == "TRUE") return true;
      if (text == "false" || text == "False" || text == "FALSE") return false;
    }
    fail(path, "expected true or false, got " + describe(value));
  }

  [[noreturn]] void fail(const std::string& key_path, const std::string& reason) const {
    throw DeploymentError(source_, key_path, reason);
  }

  std::string source_;
  fs::path directory_;
};

bool is_executable_file(const fs::path& path) {
  std::error_code error;
  return fs::is_regular_file(path, error) && ::access(path.c_str(), X_OK) == 0;
}

}  // namespace

bool parse_host(const std::string& text, Host& host, std::string& reason) {
  static const std::string kNetns = "netns:", kSsh = "ssh:";
  const std::string forms = "expected local, netns:NAME or an ssh destination [user@]machine";
  host = Host{};
  if (text == "local") return true;
  if (text.rfind(kNetns, 0) == 0) {
    host.kind = Host::Kind::kNetns;
    host.name = text.substr(kNetns.size());
    if (valid_host_word(host.name)) return true;
    reason = "a network namespace name is made of letters, digits, '_', '.' and '-' (" + forms + ")";
    return false;
  }
  host.kind = Host::Kind::kSsh;
  host.name = text.rfind(kSsh, 0) == 0 ? text.substr(kSsh.size()) : text;
  const auto at = host.name.find('@');
  const std::string user = at == std::string::npos ? "" : host.name.substr(0, at);
  const std::string machine = at == std::string::npos ? host.name : host.name.substr(at + 1);
  if (valid_host_word(machine) && (at == std::string::npos || valid_host_word(user))) return true;
  reason = forms;
  return false;
}

bool parse_server_address(const std::string& text, std::string& address, int& port, std::string& reason) {
  const std::string expected = "expected IPv4:port, e.g. 127.0.0.1:11811, got '" + text + "'";
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    reason = expected;
    return false;
  }
  address = text.substr(0, colon);
  const std::string port_text = text.substr(colon + 1);
  in_addr parsed{};
  if (inet_pton(AF_INET, address.c_str(), &parsed) != 1) {
    reason = "'" + address + "' is not an IPv4 address (" + expected + ")";
    return false;
  }
  if (address == "0.0.0.0") {
    reason = "0.0.0.0 is not an address the clients can reach: name the server's own address";
    return false;
  }
  if (port_text.size() > 5 ||
      !std::all_of(port_text.begin(), port_text.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
      std::stoi(port_text) < 1 || std::stoi(port_text) > 65535) {
    reason = "port '" + port_text + "' is not a number from 1 to 65535 (" + expected + ")";
    return false;
  }
  port = std::stoi(port_text);
  return true;
}

const char* network_mode_name(NetworkMode mode) {
  switch (mode) {
    case NetworkMode::kAuto:
      return "auto";
    case NetworkMode::kHost:
      return "host";
    case NetworkMode::kLan:
      return "lan";
  }
  return "auto";
}

const char* discovery_mode_name(DiscoveryMode mode) { return mode == DiscoveryMode::kServer ? "server" : "multicast"; }

const char* transport_mode_name(TransportMode mode) {
  switch (mode) {
    case TransportMode::kAuto:
      return "auto";
    case TransportMode::kBuiltin:
      return "builtin";
    case TransportMode::kUdp:
      return "udp";
  }
  return "auto";
}

Deployment parse_deployment(const std::string& text, const std::string& source, const fs::path& directory) {
  return Parser(source, directory).parse(text);
}

Deployment load_deployment(const std::string& file) {
  std::error_code error;
  if (!fs::exists(file, error)) throw DeploymentError(file, "", "deployment file not found");
  if (fs::is_directory(file, error)) throw DeploymentError(file, "", "is a directory, not a deployment file");
  std::ifstream in(file);
  if (!in) throw DeploymentError(file, "", "cannot open the deployment file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw DeploymentError(file, "", "cannot read the deployment file");
  const fs::path directory = fs::absolute(fs::path(file)).lexically_normal().parent_path();
  return parse_deployment(text.str(), file, directory);
}

SearchPaths SearchPaths::current() {
  SearchPaths search;
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (!error) search.self_directory = self.parent_path();
  const char* path = std::getenv("PATH");
  search.path_variable = path == nullptr ? "" : path;
  return search;
}

fs::path find_on_path(const std::string& name, const std::string& path_variable) {
  std::size_t begin = 0;
  while (begin <= path_variable.size()) {
    std::size_t end = path_variable.find(':', begin);
    if (end == std::string::npos) end = path_variable.size();
    const std::string directory = path_variable.substr(begin, end - begin);
    const fs::path candidate = fs::path(directory.empty() ? "." : directory) / name;  // POSIX: empty = cwd
    if (is_executable_file(candidate)) return fs::absolute(candidate).lexically_normal();
    begin = end + 1;
  }
  return {};
}

fs::path resolve_command(const Deployment& deployment, const RoleSpec& role, const SearchPaths& search) {
  const std::string key_path = "roles." + role.name + ".command";
  const std::string who = "role " + role.name + ": command '" + role.command + "'";
  fs::path resolved;
  if (role.command.find('/') == std::string::npos) {
    if (!search.self_directory.empty() && is_executable_file(search.self_directory / role.command))
      return (search.self_directory / role.command).lexically_normal();
    resolved = find_on_path(role.command, search.path_variable);
    if (resolved.empty())
      throw DeploymentError(deployment.file, key_path,
                            who + " not found (looked in " +
                                (search.self_directory.empty() ? std::string("the launcher's directory")
                                                               : search.self_directory.string()) +
                                ", then PATH)");
    return resolved;
  }
  const fs::path command(role.command);
  resolved = (command.is_absolute() ? command : deployment.directory / command).lexically_normal();
  std::error_code error;
  if (!fs::exists(resolved, error))
    throw DeploymentError(deployment.file, key_path, who + " not found (" + resolved.string() + ")");
  if (!is_executable_file(resolved))
    throw DeploymentError(deployment.file, key_path, who + " is not an executable file (" + resolved.string() + ")");
  return resolved;
}

}  // namespace mrlc::launch
