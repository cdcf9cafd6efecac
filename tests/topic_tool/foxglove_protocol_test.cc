// The Foxglove WebSocket protocol's messages of mrlc_topic serve, without a socket
// (components/topic_tool/foxglove_protocol.h): the server's JSON and binary frames, and what a client's
// messages do, the malformed and hostile ones included.
#include "foxglove_protocol.h"

#include <cstring>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace fox = mrlc::topic_tool::foxglove;
using nlohmann::json;

namespace {

bool channels_1_and_2(std::uint32_t id) { return id == 1 || id == 2; }

fox::Actions text(fox::ClientState& state, const std::string& message) {
  return state.handle_text(message, channels_1_and_2);
}

/// The only status of `actions`, which must be an error mentioning `part`.
void expect_error(const fox::Actions& actions, const std::string& part) {
  ASSERT_EQ(actions.statuses.size(), 1u);
  EXPECT_EQ(actions.statuses[0].level, fox::StatusLevel::kError);
  EXPECT_NE(actions.statuses[0].message.find(part), std::string::npos) << actions.statuses[0].message;
  EXPECT_TRUE(actions.subscribed_channels.empty());
}

}  // namespace

TEST(FoxgloveProtocol, ServerInfoOffersNoCapabilityAndNoPublishEncoding) {
  const json info = json::parse(fox::server_info("mrlc_topic serve", {{"domain", "7"}}, "123"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "mrlc_topic serve");
  EXPECT_EQ(info["capabilities"], json::array());  // above all no clientPublish
  EXPECT_EQ(info["supportedEncodings"], json::array());
  EXPECT_EQ(info["metadata"]["domain"], "7");
  EXPECT_EQ(info["sessionId"], "123");
}

TEST(FoxgloveProtocol, AdvertiseNamesCdrAndOmgidl) {
  fox::Channel c{3, "mrlc/robot0/joint_state", "mrlc::msg::JointState", "module mrlc { };\n\"quoted\""};
  const json a = json::parse(fox::advertise({c}));
  EXPECT_EQ(a["op"], "advertise");
  ASSERT_EQ(a["channels"].size(), 1u);
  const json& ch = a["channels"][0];
  EXPECT_EQ(ch["id"], 3);
  EXPECT_EQ(ch["topic"], "mrlc/robot0/joint_state");
  EXPECT_EQ(ch["encoding"], "cdr");
  EXPECT_EQ(ch["schemaName"], "mrlc::msg::JointState");
  EXPECT_EQ(ch["schema"], c.schema);  // escaped and read back whole
  EXPECT_EQ(ch["schemaEncoding"], "omgidl");
}

TEST(FoxgloveProtocol, StatusCarriesLevelAndMessageEvenOfBytesThatAreNotUtf8) {
  const json s = json::parse(fox::status(fox::StatusLevel::kWarning, "3 dropped"));
  EXPECT_EQ(s["op"], "status");
  EXPECT_EQ(s["level"], 1);
  EXPECT_EQ(s["message"], "3 dropped");
  EXPECT_NO_THROW(json::parse(fox::status(fox::StatusLevel::kError, "bad \xff\xfe bytes")));
}

TEST(FoxgloveProtocol, MessageDataIsOpcodeSubscriptionTimestampLittleEndianThenPayload) {
  const std::uint8_t payload[] = {0x00, 0x01, 0x00, 0x00, 0xaa};
  const std::string f = fox::message_data(0x01020304u, 0x1122334455667788ull, payload, sizeof payload);
  ASSERT_EQ(f.size(), fox::kMessageDataHeaderBytes + sizeof payload);
  const unsigned char expected_header[] = {1, 0x04, 0x03, 0x02, 0x01, 0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11};
  EXPECT_EQ(std::memcmp(f.data(), expected_header, sizeof expected_header), 0);
  EXPECT_EQ(std::memcmp(f.data() + 13, payload, sizeof payload), 0);  // encapsulation header kept
}

TEST(FoxgloveProtocol, SubscribeAndUnsubscribe) {
  fox::ClientState state;
  fox::Actions a = text(state, R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":1},{"id":7,"channelId":2}]})");
  EXPECT_TRUE(a.statuses.empty());
  EXPECT_EQ(a.subscribed_channels, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(state.subscription_on(1), 0u);
  EXPECT_EQ(state.subscription_on(2), 7u);
  a = text(state, R"({"op":"unsubscribe","subscriptionIds":[0]})");
  EXPECT_TRUE(a.statuses.empty());
  EXPECT_FALSE(state.subscription_on(1));
  EXPECT_EQ(state.subscription_on(2), 7u);
  // The channel may be subscribed again, under the freed id too.
  a = text(state, R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":1}]})");
  EXPECT_EQ(a.subscribed_channels, (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(state.subscription_count(), 2u);
}

TEST(FoxgloveProtocol, UnknownChannelDuplicateIdAndSecondSubscriptionAreRefused) {
  fox::ClientState state;
  expect_error(text(state, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99}]})"), "no such channel");
  EXPECT_EQ(state.subscription_count(), 0u);
  text(state, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  expect_error(text(state, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2}]})"), "already in use");
  expect_error(text(state, R"({"op":"subscribe","subscriptions":[{"id":2,"channelId":1}]})"), "already subscribed");
  EXPECT_EQ(state.subscription_count(), 1u);
  EXPECT_EQ(state.subscription_on(1), 1u);
  EXPECT_FALSE(state.subscription_on(2));
}

TEST(FoxgloveProtocol, MalformedMessagesGetAnErrorAndChangeNothing) {
  fox::ClientState state;
  expect_error(text(state, "{not json"), "not JSON");
  expect_error(text(state, ""), "not JSON");
  expect_error(text(state, "[1,2]"), "string \"op\"");
  expect_error(text(state, R"({"op":5})"), "string \"op\"");
  expect_error(text(state, R"({"op":"fly"})"), "unknown op 'fly'");
  expect_error(text(state, R"({"op":"subscribe"})"), "subscriptions");
  expect_error(text(state, R"({"op":"subscribe","subscriptions":{"id":1}})"), "subscriptions");
  for (const char* entry : {R"({"id":-1,"channelId":1})", R"({"id":4294967296,"channelId":1})",
                            R"({"id":1.5,"channelId":1})", R"({"id":"1","channelId":1})", R"({"channelId":1})", "3"}) {
    expect_error(text(state, std::string(R"({"op":"subscribe","subscriptions":[)") + entry + "]}"), "integers");
  }
  EXPECT_EQ(state.subscription_count(), 0u);
  const fox::Actions a = text(state, R"({"op":"unsubscribe","subscriptionIds":[5,"x"]})");
  ASSERT_EQ(a.statuses.size(), 2u);
  EXPECT_EQ(a.statuses[0].level, fox::StatusLevel::kWarning);
  // A long text is quoted back cut short.
  const fox::Actions long_op = text(state, R"({"op":")" + std::string(100000, 'x') + R"("})");
  ASSERT_EQ(long_op.statuses.size(), 1u);
  EXPECT_LT(long_op.statuses[0].message.size(), 200u);
}

TEST(FoxgloveProtocol, DeeplyNestedJsonIsParsedWithoutRecursion) {
  // Within the server's 1 MiB message limit: 500,000 levels (a recursive parser would overflow the stack).
  fox::ClientState state;
  expect_error(text(state, std::string(500000, '[') + std::string(500000, ']')), "string \"op\"");
}

TEST(FoxgloveProtocol, WritingOpsAreRefusedAsReadOnly) {
  fox::ClientState state;
  expect_error(text(state, R"({"op":"advertise","channels":[{"id":1,"topic":"x","encoding":"cdr","schemaName":"X"}]})"),
               "read-only");
  expect_error(text(state, R"({"op":"unadvertise","channelIds":[1]})"), "read-only");
  expect_error(text(state, R"({"op":"setParameters","parameters":[]})"), "no such capability");
  expect_error(text(state, R"({"op":"fetchAsset","uri":"file:///etc/passwd","requestId":1})"), "no such capability");
  expect_error(state.handle_binary(std::string("\x01\x01\x00\x00\x00payload", 12)), "read-only");
  expect_error(state.handle_binary(std::string("\x02", 1)), "no services");
  expect_error(state.handle_binary(std::string("\x09", 1)), "unknown binary opcode 9");
  expect_error(state.handle_binary(""), "empty");
}

TEST(FoxgloveProtocol, SubscriptionsAreBounded) {
  fox::ClientState state;
  json many = {{"op", "subscribe"}, {"subscriptions", json::array()}};
  for (std::uint32_t i = 0; i <= fox::ClientState::kMaxSubscriptions; ++i)
    many["subscriptions"].push_back({{"id", i}, {"channelId", i}});
  const fox::Actions a = state.handle_text(many.dump(), [](std::uint32_t) { return true; });
  EXPECT_EQ(state.subscription_count(), fox::ClientState::kMaxSubscriptions);
  ASSERT_EQ(a.statuses.size(), 1u);
  EXPECT_NE(a.statuses[0].message.find("too many"), std::string::npos);
}
