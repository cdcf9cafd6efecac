// peers.cc -- see mrlc/dds/peers.h.
#include "mrlc/dds/peers.h"
#include "mrlc/environment.h"

#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastrtps/utils/IPLocator.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace mrlc::dds {

namespace rtps = eprosima::fastrtps::rtps;

namespace {
constexpr std::string_view kMagic = "mrlc-peer";

std::string_view field(std::string_view text, std::string_view key) {
  const std::string needle = " " + std::string(key) + "=";
  const auto at = text.find(needle);
  if (at == std::string_view::npos) return {};
  const auto start = at + needle.size();
  const auto end = text.find(' ', start);
  return text.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
}
}  // namespace

std::string peer_user_data(const PeerAnnouncement& self) {
  return std::string(kMagic) + " run=" + (self.run.empty() ? "-" : self.run) + " role=" + self.role +
         " robot=" + std::to_string(self.robot);
}

std::optional<PeerAnnouncement> parse_peer_user_data(std::string_view text) {
  if (text.substr(0, kMagic.size()) != kMagic) return std::nullopt;
  PeerAnnouncement a;
  a.run = std::string(field(text, "run"));
  if (a.run == "-") a.run.clear();
  a.role = std::string(field(text, "role"));
  const std::string robot(field(text, "robot"));
  if (a.role.empty() || robot.empty() || robot.find_first_not_of("0123456789") != std::string::npos || robot.size() > 9)
    return std::nullopt;
  a.robot = static_cast<std::uint32_t>(std::stoul(robot));
  return a;
}

std::string run_token_from_environment() {
  const char* env = environment::value(environment::kRunToken);
  return env != nullptr ? std::string(env) : std::string();
}

std::string describe_prefix(const rtps::GuidPrefix_t& prefix) {
  std::ostringstream os;
  os << prefix;
  const auto* v = prefix.value;
  if (v[0] == rtps::c_VendorId_eProsima[0] && v[1] == rtps::c_VendorId_eProsima[1]) {
    // Fast DDS 2.9: bytes 2-3 a host id, 4-5 the low 16 bits of the process id (little endian), 6-7 random,
    // 8-11 the participant's number in its process (checked against the pids of processes started here).
    const unsigned pid_low = static_cast<unsigned>(v[4]) | static_cast<unsigned>(v[5]) << 8;
    char host[8];
    std::snprintf(host, sizeof host, "%02x%02x", v[2], v[3]);
    os << " (Fast DDS, process id " << pid_low << " (mod 65536), host id " << host << ")";
  } else {
    char vendor[8];
    std::snprintf(vendor, sizeof vendor, "%02x.%02x", v[0], v[1]);
    os << " (vendor id " << vendor << ")";
  }
  return os.str();
}

bool PeerTable::is_peer(const rtps::GuidPrefix_t& prefix, std::string_view role,
                        std::chrono::milliseconds grace) const {
  std::unique_lock<std::mutex> lock(mutex_);
  auto it = remotes_.find(prefix);
  // Waits once per unknown participant: a stranger's flood must not stall the reader's thread.
  if (it == remotes_.end() && grace.count() > 0 && waited_.insert(prefix).second) {
    changed_.wait_for(lock, grace, [&] { return remotes_.count(prefix) != 0; });
    it = remotes_.find(prefix);
  }
  if (it == remotes_.end() || !it->second.announced) return false;
  const PeerAnnouncement& a = *it->second.announced;
  return a.run == self_.run && a.robot == self_.robot && a.role == role;
}

std::string PeerTable::describe(const rtps::GuidPrefix_t& prefix) const {
  std::string text;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = remotes_.find(prefix);
    if (it == remotes_.end()) {
      text = "an undiscovered participant";
    } else {
      const Remote& r = it->second;
      text = "participant '" + r.name + "'";
      if (!r.announced)
        text += " (no MRLC announcement)";
      else if (r.announced->run != self_.run)
        text += " (role " + r.announced->role + " of another run)";
      else
        text += " (role " + r.announced->role + ", robot " + std::to_string(r.announced->robot) + ")";
      if (!r.address.empty()) text += " at " + r.address;
    }
  }
  return text + ", GUID prefix " + describe_prefix(prefix);
}

void PeerTable::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                         rtps::ParticipantDiscoveryInfo&& info) {
  const rtps::GuidPrefix_t prefix = info.info.m_guid.guidPrefix;
  spdlog::debug("discovery: participant '{}' {} status {}", info.info.m_participantName.to_string(),
                describe_prefix(prefix), static_cast<int>(info.status));
  std::lock_guard<std::mutex> lock(mutex_);
  switch (info.status) {
    case rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
    case rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT: {
      Remote r;
      r.name = info.info.m_participantName.to_string();
      const std::vector<rtps::octet>& data = info.info.m_userData.getValue();
      r.announced = parse_peer_user_data(std::string_view(reinterpret_cast<const char*>(data.data()), data.size()));
      for (const rtps::Locator_t& locator : info.info.metatraffic_locators.unicast) {
        if (locator.kind == LOCATOR_KIND_UDPv4 || locator.kind == LOCATOR_KIND_TCPv4) {
          r.address = rtps::IPLocator::ip_to_string(locator);
          break;
        }
      }
      remotes_[prefix] = std::move(r);
      break;
    }
    case rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
    case rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
      remotes_.erase(prefix);
      break;
  }
  changed_.notify_all();
}

#if HAVE_SECURITY
void PeerTable::onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                            rtps::ParticipantAuthenticationInfo&& info) {
  if (info.status == rtps::ParticipantAuthenticationInfo::UNAUTHORIZED_PARTICIPANT)
    spdlog::warn(
        "DDS Security: participant {} failed authentication and was refused (Fast DDS's reason is in its "
        "log above)",
        describe_prefix(info.guid.guidPrefix));
}
#endif

}  // namespace mrlc::dds
