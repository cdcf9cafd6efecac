// The deployment file of mrlc_launch: which roles to start, with which command, on which host.
//
//   roles:                                  # started in this order
//     logger: {command: mrlc_logger, args: [], host: local, finishes_run: true, required: true}
//     ...
//
// command is required; args (default []), host (default local), finishes_run (default false) and required
// (default true) are optional. Role names are [a-z_]+. Unknown keys, missing keys and wrong types are
// refused with a DeploymentError whose what() is "<file>: <key.path>: <reason>", like mrlc::ConfigError.
//
// A host is `local` (this machine), `netns:NAME` (a network namespace of this machine: `ip netns exec NAME`)
// or an ssh destination `[user@]machine` (key-based ssh; the same paths on that machine).
//
// Optional top-level keys (before or after roles):
//   discovery:                     # how the participants find each other
//     mode: multicast              # multicast (default, the DDS Simple Discovery) | server
//     server: 127.0.0.1:11811      # mode server: the Fast DDS Discovery Server, IPv4:port, the roles its clients
//     start_server: true           # the launcher starts the server itself, as role discovery_server:
//     host: local                  #   on this host (a host as above),
//     command: mrlc_discovery_server  # this program, run as <command> -i 0 -l IPv4 -p PORT
//   transport: auto                # auto (default) | builtin | udp: builtin = UDPv4 and shared memory (the
//                                  # profile's); udp = UDPv4 only; auto = udp when the roles are on more than
//                                  # one host (shared memory does not cross hosts or network namespaces)
//   network: auto                  # auto (default) | host | lan: host = shared memory and the loopback
//                                  # interface only, so nothing outside this host reaches the run; lan = every
//                                  # interface; auto = host when every role is local, lan otherwise
//   pause_tolerance_s: 20          # how long a role may stop (SIGSTOP, a VM pause, a swap storm) without ending
//                                  # the run: every role's DDS lease (mrlc_<role> --pause-tolerance-s), 1-3600;
//                                  # default: the roles' own (20 s)
//   security: {keystore: DIR}      # DDS Security with the keystore DIR (deploy/keys init DIR; relative to this
//                                  # file's directory): every role authenticates with its own identity and may
//                                  # write only its own topics; or `security: none`. Roles on more than one host
//                                  # need one of the two: the launcher refuses such a deployment without it.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mrlc/validation_error.h"

namespace mrlc::launch {

/// A deployment that was refused: "<source>: <key.path>: <reason>" (or "<source>: <reason>"), the same error
/// as a refused configuration's.
using DeploymentError = ValidationError;

/// Where a role runs.
struct Host {
  enum class Kind { kLocal, kNetns, kSsh };
  Kind kind = Kind::kLocal;
  std::string name;  ///< the namespace (kNetns) or the ssh destination (kSsh); empty for kLocal
};

/// Parses a host value; returns false (and a reason) when it is none of the accepted forms.
bool parse_host(const std::string& text, Host& host, std::string& reason);

enum class DiscoveryMode { kMulticast, kServer };
enum class TransportMode { kAuto, kBuiltin, kUdp };
enum class NetworkMode { kAuto, kHost, kLan };
enum class SecurityMode { kUnset, kNone, kKeystore };

struct SecuritySpec {
  SecurityMode mode = SecurityMode::kUnset;
  std::filesystem::path keystore;  ///< absolute (mode kKeystore)
};

struct DiscoverySpec {
  DiscoveryMode mode = DiscoveryMode::kMulticast;
  std::string server;        ///< "IPv4:port" (mode server)
  std::string address;       ///< its IPv4 part
  int port = 0;              ///< its port
  bool start_server = true;  ///< mode server: the launcher starts it
  std::string host = "local";
  std::string command = "mrlc_discovery_server";  ///< resolved like a role's command
};

/// Parses "IPv4:port" into address and port; false with a reason when malformed.
bool parse_server_address(const std::string& text, std::string& address, int& port, std::string& reason);

/// The name of the role the launcher adds for the discovery server it starts.
inline constexpr const char* kDiscoveryServerRole = "discovery_server";

struct RoleSpec {
  std::string name;
  std::string command;            ///< as written in the file
  std::vector<std::string> args;  ///< the role's own arguments, before the common ones
  std::string host = "local";
  bool finishes_run = false;  ///< the run is complete when every such role has exited 0
  bool required = true;       ///< its death before the run is complete fails the run
};

struct Deployment {
  std::string file;                 ///< as given (used in messages)
  std::filesystem::path directory;  ///< absolute directory of the file: base of relative commands
  std::vector<RoleSpec> roles;      ///< in file order
  DiscoverySpec discovery;
  TransportMode transport = TransportMode::kAuto;
  NetworkMode network = NetworkMode::kAuto;
  SecuritySpec security;
  std::optional<double> pause_tolerance_s;  ///< passed to every role as --pause-tolerance-s
};

/// "multicast" / "server", "auto" / "builtin" / "udp".
const char* discovery_mode_name(DiscoveryMode mode);
const char* transport_mode_name(TransportMode mode);
const char* network_mode_name(NetworkMode mode);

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
