// The DDS Security documents read back as text: each role's permissions grant exactly the table's topics,
// the observer publishes nothing, the validity and subject appear as Fast DDS 2.9.1 compares them, bad
// arguments are refused.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "mrlc/dds/roles.h"
#include "mrlc/security/documents.h"

namespace {

using mrlc::security::DocumentError;
using mrlc::security::DocumentOptions;
using mrlc::security::Enclave;

DocumentOptions options() {
  DocumentOptions o;
  o.not_before = "2026-01-01T00:00:00";
  o.not_after = "2027-01-01T00:00:00Z";
  return o;
}

// The text of every <tag>...</tag> in `xml`, in order.
std::vector<std::string> elements(const std::string& xml, const std::string& tag) {
  std::vector<std::string> found;
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  for (auto at = xml.find(open); at != std::string::npos; at = xml.find(open, at)) {
    at += open.size();
    const auto end = xml.find(close, at);
    if (end == std::string::npos) break;
    found.push_back(xml.substr(at, end - at));
    at = end + close.size();
  }
  return found;
}

// The <topic>s of the one <kind> block of the one allow rule (empty when there is no such block).
std::vector<std::string> granted(const std::string& xml, const std::string& kind) {
  const auto blocks = elements(xml, kind);
  EXPECT_LE(blocks.size(), 1u) << kind << " blocks";
  if (blocks.empty()) return {};
  auto topics = elements(blocks.front(), "topic");
  std::sort(topics.begin(), topics.end());
  return topics;
}

std::vector<std::string> expected(std::uint32_t robot, const std::vector<std::string_view>& leaves) {
  std::vector<std::string> topics;
  for (std::string_view leaf : leaves) topics.push_back("mrlc/robot" + std::to_string(robot) + "/" + std::string(leaf));
  std::sort(topics.begin(), topics.end());
  return topics;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(RoleTable, IsTheReviewedOneLiterally) {
  std::ifstream in(std::string(MRLC_SOURCE_DIR) + "/tests/security/role_grants.expected");
  ASSERT_TRUE(in) << "tests/security/role_grants.expected";
  std::vector<std::string> expected_lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') expected_lines.push_back(line);
  std::vector<std::string> table;
  for (const auto& grants : mrlc::dds::role_grants()) {
    for (std::string_view leaf : grants.publish)
      table.push_back(std::string(grants.role) + " publish " + std::string(leaf));
    for (std::string_view leaf : grants.subscribe)
      table.push_back(std::string(grants.role) + " subscribe " + std::string(leaf));
  }
  EXPECT_EQ(table, expected_lines) << "the role table is the security policy: review a change, then pin it";
}

TEST(RoleTable, EveryTopicHasExactlyOnePublisherAndEveryReadTopicOne) {
  std::map<std::string, std::vector<std::string>> publishers;
  for (const auto& grants : mrlc::dds::role_grants())
    for (std::string_view leaf : grants.publish) publishers[std::string(leaf)].emplace_back(grants.role);
  for (const auto& [leaf, roles] : publishers) {
    EXPECT_EQ(roles.size(), 1u) << leaf << " has " << roles.size() << " publishers";
    EXPECT_EQ(mrlc::dds::writer_role(leaf), std::optional<std::string_view>(roles.front())) << leaf;
  }
  for (const auto& grants : mrlc::dds::role_grants()) {
    EXPECT_EQ(publishers.count("status/" + std::string(grants.role)), 1u) << "the heartbeat of " << grants.role;
    for (std::string_view leaf : grants.subscribe) {
      EXPECT_EQ(publishers.count(std::string(leaf)), 1u) << grants.role << " reads " << leaf << ", which nobody writes";
      EXPECT_NE(mrlc::dds::writer_role(leaf), std::optional<std::string_view>(grants.role))
          << grants.role << " reads its own " << leaf;
    }
  }
}

TEST(RoleTable, GivesEachEndpointThePeersItWaitsFor) {
  using mrlc::dds::expected_peers;
  const std::vector<std::pair<std::string_view, int>> writers = {
      {"plant_trace", 3},   {"force_trace", 2},   {"feedforward", 2},  {"trial_control", 2}, {"trial_summary", 1},
      {"joint_state", 1},   {"servo_command", 1}, {"plant_state", 0},  {"force", 0},         {"status/learner", 1},
      {"status/logger", 1}, {"status/plant", 2},  {"no_such_topic", 0}};
  for (const auto& [leaf, readers] : writers) EXPECT_EQ(expected_peers(leaf, true), readers) << "writer " << leaf;
  for (std::string_view leaf : {"plant_trace", "servo_command", "status/servo"})
    EXPECT_EQ(expected_peers(leaf, false), 1) << "reader " << leaf << ": its one writer";
  EXPECT_EQ(expected_peers("no_such_topic", false), 0);
  using V = std::vector<std::string_view>;
  EXPECT_EQ(mrlc::dds::status_roles_read_by("learner"), (V{"plant", "servo", "force_sensor", "logger"}));
  EXPECT_EQ(mrlc::dds::status_roles_read_by("logger"), (V{"plant", "servo", "force_sensor", "learner"}));
  EXPECT_EQ(mrlc::dds::status_roles_read_by("plant"), V{});
  EXPECT_EQ(mrlc::dds::status_roles_read_by("nobody"), V{});
}

TEST(SecurityDocuments, EachRoleGrantsExactlyItsTopicsOfItsRobot) {
  for (const auto& grants : mrlc::dds::role_grants()) {
    for (std::uint32_t robot : {0u, 3u}) {
      SCOPED_TRACE(std::string(grants.role) + " of robot " + std::to_string(robot));
      const std::string xml = mrlc::security::permissions_xml(Enclave{std::string(grants.role), robot}, options());
      EXPECT_EQ(granted(xml, "publish"), expected(robot, grants.publish));
      EXPECT_EQ(granted(xml, "subscribe"), expected(robot, grants.subscribe));
      EXPECT_EQ(count(xml, "<grant "), 1u);
      EXPECT_EQ(count(xml, "<allow_rule>"), 1u);
      EXPECT_EQ(count(xml, "<deny_rule>"), 0u);
      EXPECT_EQ(elements(xml, "default"), std::vector<std::string>{"DENY"});
      EXPECT_EQ(count(xml, "*"), 0u) << "no wildcard in a role's grant";
    }
  }
}

TEST(SecurityDocuments, ObserverReadsEveryMrlcTopicAndPublishesNothing) {
  const std::string xml = mrlc::security::permissions_xml(Enclave{"observer", std::nullopt}, options());
  EXPECT_EQ(count(xml, "<publish>"), 0u);
  EXPECT_EQ(granted(xml, "subscribe"), std::vector<std::string>{"mrlc/*"});
  EXPECT_EQ(elements(xml, "default"), std::vector<std::string>{"DENY"});
  EXPECT_EQ(elements(xml, "subject_name"), std::vector<std::string>{"CN=observer,O=MRLC"});
}

TEST(SecurityDocuments, ValidityAndSubjectAsFastDdsComparesThem) {
  DocumentOptions o = options();
  o.subject_base = mrlc::security::parse_subject_base("C=DE, O=MRLC,OU=lab 2");
  const std::string xml = mrlc::security::permissions_xml(Enclave{"servo", 1}, o);
  EXPECT_EQ(elements(xml, "not_before"), std::vector<std::string>{"2026-01-01T00:00:00Z"});
  EXPECT_EQ(elements(xml, "not_after"), std::vector<std::string>{"2027-01-01T00:00:00Z"});
  // RFC 2253 order (most specific first), as X509_NAME_print_ex prints the certificate's subject.
  EXPECT_EQ(elements(xml, "subject_name"), std::vector<std::string>{"CN=robot1.servo,OU=lab 2,O=MRLC,C=DE"});
  EXPECT_EQ(mrlc::security::openssl_subject(mrlc::security::enclave_subject(Enclave{"servo", 1}, o)),
            "/C=DE/O=MRLC/OU=lab 2/CN=robot1.servo");
  EXPECT_NE(xml.find("<grant name=\"robot1.servo\">"), std::string::npos);
}

TEST(SecurityDocuments, DomainsAllOrOne) {
  DocumentOptions o = options();
  const std::string all = mrlc::security::permissions_xml(Enclave{"plant", 0}, o);
  EXPECT_EQ(elements(all, "id_range"), std::vector<std::string>{"<min>0</min><max>232</max>"});
  o.domain = 171;
  const std::string one = mrlc::security::permissions_xml(Enclave{"plant", 0}, o);
  EXPECT_EQ(elements(one, "id"), std::vector<std::string>{"171"});
  EXPECT_EQ(elements(mrlc::security::governance_xml(o), "id"), std::vector<std::string>{"171"});
}

TEST(SecurityDocuments, GovernanceProtectsEverything) {
  const std::string xml = mrlc::security::governance_xml(options());
  EXPECT_EQ(elements(xml, "allow_unauthenticated_participants"), std::vector<std::string>{"false"});
  EXPECT_EQ(elements(xml, "enable_join_access_control"), std::vector<std::string>{"true"});
  for (const char* kind : {"discovery_protection_kind", "liveliness_protection_kind", "rtps_protection_kind"})
    EXPECT_EQ(elements(xml, kind), std::vector<std::string>{"ENCRYPT"}) << kind;
  EXPECT_EQ(elements(xml, "topic_expression"), (std::vector<std::string>{"mrlc/*", "*"}));
  for (const char* flag : {"enable_discovery_protection", "enable_liveliness_protection", "enable_read_access_control",
                           "enable_write_access_control"})
    EXPECT_EQ(elements(xml, flag), (std::vector<std::string>{"true", "true"})) << flag;
  // Every RTPS message is encrypted (rtps_protection_kind above); the payloads once more only on request.
  for (const char* kind : {"metadata_protection_kind", "data_protection_kind"})
    EXPECT_EQ(elements(xml, kind), (std::vector<std::string>{"NONE", "NONE"})) << kind;
  auto o = options();
  o.payload_encryption = true;
  for (const char* kind : {"metadata_protection_kind", "data_protection_kind"})
    EXPECT_EQ(elements(mrlc::security::governance_xml(o), kind), (std::vector<std::string>{"ENCRYPT", "ENCRYPT"}))
        << kind;
}

TEST(SecurityDocuments, RefusesRolesOutsideTheTable) {
  EXPECT_THROW(mrlc::security::permissions_xml(Enclave{"discovery_server", 0}, options()), DocumentError);
  EXPECT_THROW(mrlc::security::deployment_enclaves(1, {"plant", "planet"}), DocumentError);
  EXPECT_THROW(mrlc::security::deployment_enclaves(1, {"observer"}), DocumentError);
  EXPECT_THROW(mrlc::security::deployment_enclaves(1, {"plant", "plant"}), DocumentError);
  EXPECT_THROW(mrlc::security::deployment_enclaves(0, {"plant"}), DocumentError);
  for (const auto& grants : mrlc::dds::role_grants()) {
    try {
      (void)mrlc::security::permissions_xml(Enclave{std::string(grants.role), std::nullopt}, options());
      ADD_FAILURE() << "role " << grants.role << " without a robot id was granted";
    } catch (const DocumentError& e) {
      EXPECT_NE(std::string(e.what()).find("needs a robot id"), std::string::npos) << e.what();
    }
  }
  const auto enclaves = mrlc::security::deployment_enclaves(2, {"servo", "plant"});
  std::vector<std::string> paths;
  for (const auto& e : enclaves) paths.push_back(e.path());
  EXPECT_EQ(paths,
            (std::vector<std::string>{"robot0/servo", "robot0/plant", "robot1/servo", "robot1/plant", "observer"}));
}

TEST(SecurityDocuments, RefusesBadDatesAndSubjects) {
  DocumentOptions o = options();
  for (const char* bad : {"2026-02-29T00:00:00", "2026-13-01T00:00:00", "2026-01-01 00:00:00", "2026-01-01T24:00:00",
                          "2026-01-01", "2026-01-01T00:00:00+01:00", ""}) {
    o.not_before = bad;
    EXPECT_THROW(mrlc::security::permissions_xml(Enclave{"plant", 0}, o), DocumentError) << bad;
  }
  o = options();
  o.not_after = o.not_before;
  EXPECT_THROW(mrlc::security::permissions_xml(Enclave{"plant", 0}, o), DocumentError);
  EXPECT_EQ(mrlc::security::normalise_utc_time("2028-02-29T23:59:59"), "2028-02-29T23:59:59Z");
  // The Gregorian rule: a century is a leap year only when divisible by 400.
  EXPECT_EQ(mrlc::security::normalise_utc_time("2000-02-29T00:00:00"), "2000-02-29T00:00:00Z");
  for (const char* bad : {"2100-02-29T00:00:00", "2200-02-29T00:00:00", "2027-02-29T00:00:00", "2028-02-30T00:00:00",
                          "2026-04-31T00:00:00", "2026-01-32T00:00:00", "2026-01-00T00:00:00", "2026-00-10T00:00:00",
                          "1969-12-31T23:59:59", "2026-01-01T23:60:00", "2026-01-01T23:59:60"})
    EXPECT_THROW(mrlc::security::normalise_utc_time(bad), DocumentError) << bad;
  for (const char* good : {"2026-12-31T23:59:59", "2026-04-30T00:00:00", "1970-01-01T00:00:00Z", "2400-02-29T12:00:00"})
    EXPECT_NO_THROW(mrlc::security::normalise_utc_time(good)) << good;
  for (const char* bad : {"", "CN=x", "O=a,b", "O=M,RLC", "O=a+b", "O=\"x\"", "O=a/b", "X=1", "O="})
    EXPECT_THROW(mrlc::security::parse_subject_base(bad), DocumentError) << bad;
}

TEST(SecurityDocuments, WritesEveryEnclave) {
  const auto dir = std::filesystem::temp_directory_path() / ("mrlc_documents_test." + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto enclaves = mrlc::security::deployment_enclaves(2, {"plant", "servo"});
  const auto written = mrlc::security::write_documents(dir, enclaves, options());
  EXPECT_EQ(written.size(), 1 + 2 * enclaves.size());
  for (const char* file : {"governance.xml", "enclaves/robot1/servo/permissions.xml", "enclaves/observer/subject"})
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / file)) << file;
  std::ifstream subject(dir / "enclaves/robot1/plant/subject");
  std::string line;
  std::getline(subject, line);
  EXPECT_EQ(line, "/O=MRLC/CN=robot1.plant");
  std::filesystem::remove_all(dir);
}

}  // namespace
