// The peer check of an unsecured run (mrlc/dds/peers.h), driven by discovery callbacks made by hand: a
// writer's participant is taken for the run's own process of a role only when it announced the run's token,
// the robot and exactly that role. A forger that has read the token from discovery and announces it, but
// under a role that does not own the topic, is no peer for that topic.
#include <gtest/gtest.h>

#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>

#include <string>
#include <vector>

#include "mrlc/dds/peers.h"
#include "mrlc/dds/roles.h"

namespace mrlc::dds {
namespace {

namespace rtps = eprosima::fastrtps::rtps;

rtps::GuidPrefix_t prefix(unsigned char id) {
  rtps::GuidPrefix_t p;
  p.value[0] = 0x01;
  p.value[1] = 0x0f;
  p.value[11] = id;
  return p;
}

/// Feeds the table one discovery callback of a participant with this USER_DATA.
void discover(
    PeerTable& table, const rtps::GuidPrefix_t& who, const std::string& user_data,
    rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS status = rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) {
  rtps::ParticipantProxyData data{rtps::RTPSParticipantAllocationAttributes()};
  data.m_guid.guidPrefix = who;
  data.m_participantName = "mrlc_test";
  data.m_userData.setValue(std::vector<rtps::octet>(user_data.begin(), user_data.end()));
  rtps::ParticipantDiscoveryInfo info(data);
  info.status = status;
  table.on_participant_discovery(nullptr, std::move(info));
}

const PeerAnnouncement kSelf{"token-A", "learner", 2};

std::string announce(const std::string& run, const std::string& role, std::uint32_t robot) {
  return peer_user_data(PeerAnnouncement{run, role, robot});
}

TEST(PeerTable, ThisRunsProcessOfTheOwningRoleIsAPeerForItsTopicOnly) {
  PeerTable table(kSelf);
  discover(table, prefix(1), announce("token-A", "plant", 2));
  EXPECT_TRUE(table.is_peer(prefix(1), "plant"));
  for (const RoleGrants& grants : role_grants()) {
    if (grants.role == "plant") continue;
    EXPECT_FALSE(table.is_peer(prefix(1), grants.role)) << "the plant taken for the " << grants.role;
  }
}

TEST(PeerTable, AForgerWithTheRunTokenIsNoPeerForATopicItsAnnouncedRoleDoesNotOwn) {
  // The forger read the token in discovery and announces it, as the logger: it may not write servo_command.
  PeerTable table(kSelf);
  discover(table, prefix(7), announce("token-A", "logger", 2));
  const auto owner = writer_role("servo_command");
  ASSERT_TRUE(owner.has_value());
  EXPECT_FALSE(table.is_peer(prefix(7), *owner));
  EXPECT_TRUE(table.is_peer(prefix(7), "logger"));
}

TEST(PeerTable, AnotherRunAnotherRobotOrNoAnnouncementIsNoPeer) {
  PeerTable table(kSelf);
  discover(table, prefix(1), announce("token-B", "plant", 2));
  discover(table, prefix(2), announce("token-A", "plant", 3));
  discover(table, prefix(3), "not an announcement");
  discover(table, prefix(4), announce("", "plant", 2));
  for (unsigned char id : {1, 2, 3, 4}) EXPECT_FALSE(table.is_peer(prefix(id), "plant")) << "participant " << int{id};
  EXPECT_FALSE(table.is_peer(prefix(9), "plant")) << "never discovered";
  EXPECT_NE(table.describe(prefix(1)).find("of another run"), std::string::npos) << table.describe(prefix(1));
  EXPECT_NE(table.describe(prefix(3)).find("no MRLC announcement"), std::string::npos);
  EXPECT_NE(table.describe(prefix(9)).find("undiscovered"), std::string::npos);
}

TEST(PeerTable, AParticipantThatLeftOrChangedItsAnnouncementIsJudgedAnew) {
  PeerTable table(kSelf);
  discover(table, prefix(1), announce("token-A", "servo", 2));
  ASSERT_TRUE(table.is_peer(prefix(1), "servo"));
  discover(table, prefix(1), announce("token-A", "servo", 5), rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT);
  EXPECT_FALSE(table.is_peer(prefix(1), "servo")) << "it now announces another robot";
  discover(table, prefix(1), announce("token-A", "servo", 2), rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT);
  ASSERT_TRUE(table.is_peer(prefix(1), "servo"));
  discover(table, prefix(1), "", rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT);
  EXPECT_FALSE(table.is_peer(prefix(1), "servo")) << "removed";
  discover(table, prefix(2), announce("token-A", "servo", 2));
  discover(table, prefix(2), "", rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT);
  EXPECT_FALSE(table.is_peer(prefix(2), "servo")) << "dropped";
}

TEST(PeerAnnouncement, ReadsBackWhatItWroteAndRefusesMalformedText) {
  const PeerAnnouncement a{"tok", "force_sensor", 12};
  const auto parsed = parse_peer_user_data(peer_user_data(a));
  ASSERT_TRUE(parsed.has_value());
  EXPECT_EQ(parsed->run, "tok");
  EXPECT_EQ(parsed->role, "force_sensor");
  EXPECT_EQ(parsed->robot, 12u);
  const auto no_token = parse_peer_user_data(peer_user_data(PeerAnnouncement{"", "plant", 0}));
  ASSERT_TRUE(no_token.has_value());
  EXPECT_EQ(no_token->run, "");
  for (const char* bad : {"", "mrlc-peer", "mrlc-peer run=t role= robot=1", "mrlc-peer run=t role=plant robot=",
                          "mrlc-peer run=t role=plant robot=-1", "mrlc-peer run=t role=plant robot=1x",
                          "mrlc-peer run=t role=plant robot=1234567890", "other run=t role=plant robot=1"})
    EXPECT_FALSE(parse_peer_user_data(bad).has_value()) << "'" << bad << "'";
}

}  // namespace
}  // namespace mrlc::dds
