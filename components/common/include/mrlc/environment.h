// environment.h -- the environment contract between mrlc_launch and the processes it starts: the one
// spelling of each variable, for the launcher that sets it and the DDS layer (and tools) that read it.
//
//   MRLC_RUN_TOKEN=<hex>                  this launch's random token, announced by every role (dds/peers.h)
//   MRLC_DDS_TRANSPORT=udp|builtin        udp: UDPv4 only (roles on several hosts, or transport: udp)
//   MRLC_DDS_DISCOVERY_SERVER=IPv4:port   discovery as a client of that Fast DDS Discovery Server
//   MRLC_DDS_NETWORK=host|any             host: shared memory and loopback only (a one-host deployment)
//   MRLC_DDS_KEYSTORE=DIR                 DDS Security: the keystore; each role takes enclave robot<R>/<role>
//   MRLC_DDS_PROFILES=FILE                the QoS profiles XML instead of the installed one (tests, tools)
// Plain names, no other dependency: the launcher, the DDS layer and the tools include it alike.
#pragma once

#include <cstdlib>
#include <string>
#include <string_view>

namespace mrlc::environment {

inline constexpr std::string_view kRunToken = "MRLC_RUN_TOKEN";
inline constexpr std::string_view kTransport = "MRLC_DDS_TRANSPORT";
inline constexpr std::string_view kDiscoveryServer = "MRLC_DDS_DISCOVERY_SERVER";
inline constexpr std::string_view kNetwork = "MRLC_DDS_NETWORK";
inline constexpr std::string_view kKeystore = "MRLC_DDS_KEYSTORE";
inline constexpr std::string_view kProfiles = "MRLC_DDS_PROFILES";

/// The variable's value, or nullptr when it is unset or empty (an empty value means the default, as unset).
inline const char* value(std::string_view name) {
  const char* text = std::getenv(std::string(name).c_str());
  return text != nullptr && *text != '\0' ? text : nullptr;
}

/// "NAME=value", as a process's environment holds it.
inline std::string assignment(std::string_view name, std::string_view value) {
  return std::string(name) + "=" + std::string(value);
}

}  // namespace mrlc::environment
