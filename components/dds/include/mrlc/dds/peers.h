// peers.h -- which remote participants are this deployment's own processes, and of which role.
//
// Every component announces itself in its participant's USER_DATA: "mrlc-peer run=<token> role=<role>
// robot=<R>", where the token is the random run token mrlc_launch hands every role of one launch
// ($MRLC_RUN_TOKEN). A component uses a sample only when its writer's participant announced the run's
// token, the role that owns the topic (roles.h) and the robot; anything else is rejected, counted and
// logged with the writer's GUID (and process id, host id and address where known). A reader or writer
// counts as matched for READY only with such peers, so a stranger present before the launch cannot stand
// in for a missing role.
//
// What it does not stop: the token travels in clear in discovery, so a program on the network that reads
// it can announce the same and be taken for a peer (a forged identity). That is what DDS Security is for
// (security.h): with a keystore, only authenticated participants join and each role's permissions bind
// what it may write.
#pragma once

#include <fastdds/rtps/common/Guid.h>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>

namespace mrlc::dds {

/// What a participant announced about itself.
struct PeerAnnouncement {
  std::string run;  ///< the run token ("" when the launcher gave none)
  std::string role;
  std::uint32_t robot = 0;
};

/// The USER_DATA text of a component.
std::string peer_user_data(const PeerAnnouncement& self);
/// Parses it back; nullopt when the text is not an MRLC announcement.
std::optional<PeerAnnouncement> parse_peer_user_data(std::string_view text);

/// $MRLC_RUN_TOKEN, or "" when unset.
std::string run_token_from_environment();

/// "01.0f.a2.7c.40.12.9e.51.00.00.00.00 (Fast DDS, process id 4672 (mod 65536), host id a27c)".
std::string describe_prefix(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix);

/// The remote participants discovered, fed by Fast DDS's discovery callbacks (install as the participant's
/// listener; it also logs a failed authentication of a remote participant, with Fast DDS's status).
class PeerTable : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  /// `self`: this component's run token and robot; peers must announce the same.
  explicit PeerTable(PeerAnnouncement self) : self_(std::move(self)) {}

  /// Whether the participant of `prefix` is this run's own process of `role`. A prefix not yet seen waits up
  /// to `grace` for its discovery callback, once (Fast DDS announces a participant to its listener just after
  /// it matched its builtin endpoints, so a sample can in principle arrive first).
  bool is_peer(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix, std::string_view role,
               std::chrono::milliseconds grace = std::chrono::milliseconds(0)) const;
  /// "participant 'mrlc_servo' announcing role servo robot 0 of another run at 127.0.0.1, GUID ..." for logs.
  std::string describe(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const;

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
#if HAVE_SECURITY
  void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant* participant,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
#endif

 private:
  struct Remote {
    std::string name;
    std::string address;
    std::optional<PeerAnnouncement> announced;
  };
  const PeerAnnouncement self_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::map<eprosima::fastrtps::rtps::GuidPrefix_t, Remote> remotes_;
  mutable std::set<eprosima::fastrtps::rtps::GuidPrefix_t> waited_;  // unknown prefixes already waited for
};

}  // namespace mrlc::dds
