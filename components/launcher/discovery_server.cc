// mrlc_discovery_server: a Fast DDS Discovery Server that knows the MRLC types, started by mrlc_launch for
// `discovery: {mode: server, ...}`.
//
//   mrlc_discovery_server -i ID -l IPv4 -p PORT
//
// The same command line and the same server as `fast-discovery-server` / `fastdds discovery` (Debian
// fastdds-tools): GUID prefix 44.53.<ID>.5f.45.50.52.4f.53.49.4d.41, listening on UDPv4 IPv4:PORT, so the
// clients reach it as server ID at that address. Why not that program itself: Fast DDS 2.9.1's server builds a
// DynamicType from every TypeObject its clients announce, and for the MRLC types (sequences inside structs)
// it dereferences a null TypeIdentifier and dies of SIGSEGV as the first endpoint arrives
// (TypeObjectFactory::get_sequence_identifier, from PDP::check_and_notify_type_discovery). With the types
// registered first, as here, the server finds them known and never builds one.
//
// Runs until SIGINT or SIGTERM, then deletes its participant and exits 0. Exit status 2: bad arguments;
// 1: the participant could not be created.
#include <mrlc_idl/mrlcTypeObject.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

int usage(const char* why) {
  std::fprintf(stderr, "mrlc_discovery_server: %s\nusage: mrlc_discovery_server -i ID -l IPv4 -p PORT\n", why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int id = 0;
  std::string address = "127.0.0.1";
  long port = rtps::DEFAULT_ROS2_SERVER_PORT;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "-h" || flag == "--help") {
      usage("a Fast DDS Discovery Server that knows the MRLC types");
      return 0;
    }
    if (i + 1 >= argc) return usage(("missing value after " + flag).c_str());
    const char* value = argv[++i];
    char* end = nullptr;
    if (flag == "-i" || flag == "--server-id") {
      id = static_cast<int>(std::strtol(value, &end, 10));
      if (*end != '\0' || id < 0 || id > 255) return usage("-i: expected a server id from 0 to 255");
    } else if (flag == "-l" || flag == "--ip-address") {
      address = value;
      if (!rtps::IPLocator::isIPv4(address)) return usage("-l: expected an IPv4 address");
    } else if (flag == "-p" || flag == "--port") {
      port = std::strtol(value, &end, 10);
      if (*end != '\0' || port < 1 || port > 65535) return usage("-p: expected a port from 1 to 65535");
    } else {
      return usage(("unknown option " + flag).c_str());
    }
  }

  // SIGINT and SIGTERM are waited for below; blocked before any Fast DDS thread starts.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  registermrlcTypes();

  fdds::DomainParticipantQos qos;
  qos.name("mrlc_discovery_server");
  auto& builtin = qos.wire_protocol().builtin;
  builtin.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::SERVER;
  if (!rtps::get_server_client_default_guidPrefix(id, qos.wire_protocol().prefix)) {
    std::fprintf(stderr, "mrlc_discovery_server: no default GUID prefix for server id %d\n", id);
    return 2;
  }
  rtps::Locator_t locator;
  rtps::IPLocator::setIPv4(locator, address);
  locator.port = static_cast<std::uint32_t>(port);
  builtin.metatrafficUnicastLocatorList.push_back(locator);

  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* participant = factory->create_participant(0, qos);
  if (participant == nullptr) {
    std::fprintf(stderr, "mrlc_discovery_server: cannot create the server participant on UDPv4 %s:%ld\n",
                 address.c_str(), port);
    return 1;
  }
  std::ostringstream prefix;
  prefix << qos.wire_protocol().prefix;
  std::printf("### mrlc discovery server running: server id %d, GUID prefix %s, UDPv4 %s:%ld ###\n", id,
              prefix.str().c_str(), address.c_str(), port);
  std::fflush(stdout);

  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  std::printf("received %s, stopping\n", signal_number == SIGINT ? "SIGINT" : "SIGTERM");
  std::fflush(stdout);
  factory->delete_participant(participant);
  return 0;
}
