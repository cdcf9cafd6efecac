#include "foxglove_protocol.h"

#include <limits>

#include <nlohmann/json.hpp>

namespace mrlc::topic_tool::foxglove {

namespace {

using nlohmann::json;

/// A client's text quoted back in a status, cut short: an error answer is never much larger than its cause.
std::string quoted(const std::string& text) {
  constexpr std::size_t kMax = 64;
  return "'" + (text.size() <= kMax ? text : text.substr(0, kMax) + "...") + "'";
}

std::optional<std::uint32_t> uint32_of(const json& value) {
  if (!value.is_number_integer()) return std::nullopt;  // unsigned or signed integers, no floats
  if (value.is_number_unsigned()) {
    const auto v = value.get<std::uint64_t>();
    if (v > std::numeric_limits<std::uint32_t>::max()) return std::nullopt;
    return static_cast<std::uint32_t>(v);
  }
  const auto v = value.get<std::int64_t>();
  if (v < 0 || v > std::numeric_limits<std::uint32_t>::max()) return std::nullopt;
  return static_cast<std::uint32_t>(v);
}

void error(Actions& actions, std::string message) {
  actions.statuses.push_back({StatusLevel::kError, std::move(message)});
}

void put_le(std::string& out, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xff));
}

}  // namespace

std::string server_info(const std::string& name, const std::map<std::string, std::string>& metadata,
                        const std::string& session_id) {
  json info = {{"op", "serverInfo"},
               {"name", name},
               // None: the server only reads the domain (no clientPublish, parameters, services, time, assets).
               {"capabilities", json::array()},
               // The encodings a client may publish in: none, as nothing is published.
               {"supportedEncodings", json::array()},
               {"metadata", metadata},
               {"sessionId", session_id}};
  return info.dump();
}

std::string advertise(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const Channel& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", "cdr"},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", "omgidl"}});
  }
  return json{{"op", "advertise"}, {"channels", std::move(list)}}.dump();
}

std::string status(StatusLevel level, const std::string& message) {
  // dump's replace mode: a client's bytes that are not UTF-8 (quoted back in an error) cannot make it throw.
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

std::string message_data(std::uint32_t subscription_id, std::uint64_t timestamp_ns, const std::uint8_t* payload,
                         std::size_t size) {
  std::string frame;
  frame.reserve(kMessageDataHeaderBytes + size);
  frame.push_back(static_cast<char>(kMessageDataOpcode));
  put_le(frame, subscription_id, 4);
  put_le(frame, timestamp_ns, 8);
  frame.append(reinterpret_cast<const char*>(payload), size);
  return frame;
}

Actions ClientState::handle_text(const std::string& text, const std::function<bool(std::uint32_t)>& channel_exists) {
  Actions actions;
  // No exceptions: a malformed text is answered, not thrown at the server's io thread.
  const json message = json::parse(text, nullptr, false);
  if (message.is_discarded()) {
    error(actions, "not JSON: " + quoted(text));
    return actions;
  }
  if (!message.is_object() || !message.contains("op") || !message["op"].is_string()) {
    error(actions, "expected a JSON object with a string \"op\"");
    return actions;
  }
  const std::string op = message["op"].get<std::string>();
  if (op == "subscribe") {
    subscribe(message, channel_exists, actions);
  } else if (op == "unsubscribe") {
    unsubscribe(message, actions);
  } else if (op == "advertise" || op == "unadvertise") {
    error(actions, "op '" + op + "' refused: this server is read-only (no clientPublish capability)");
  } else if (op == "getParameters" || op == "setParameters" || op == "subscribeParameterUpdates" ||
             op == "unsubscribeParameterUpdates" || op == "subscribeConnectionGraph" ||
             op == "unsubscribeConnectionGraph" || op == "fetchAsset") {
    error(actions, "op '" + op + "' refused: this server offers no such capability (it only streams topics)");
  } else {
    error(actions, "unknown op " + quoted(op));
  }
  return actions;
}

void ClientState::subscribe(const nlohmann::json& message, const std::function<bool(std::uint32_t)>& channel_exists,
                            Actions& actions) {
  const auto list = message.find("subscriptions");
  if (list == message.end() || !list->is_array()) {
    error(actions, "subscribe: expected \"subscriptions\": [{\"id\": N, \"channelId\": N}, ...]");
    return;
  }
  for (const json& s : *list) {
    const auto id = s.is_object() && s.contains("id") ? uint32_of(s["id"]) : std::nullopt;
    const auto channel = s.is_object() && s.contains("channelId") ? uint32_of(s["channelId"]) : std::nullopt;
    if (!id || !channel) {
      error(actions, "subscribe: a subscription needs \"id\" and \"channelId\", integers of 0 to 2^32-1");
      continue;
    }
    const std::string what =
        "subscribe: subscription " + std::to_string(*id) + " to channel " + std::to_string(*channel) + " refused: ";
    if (!channel_exists(*channel)) {
      error(actions, what + "no such channel");
    } else if (channel_of_.count(*id)) {
      error(actions, what + "subscription id already in use");
    } else if (const auto other = subscription_of_.find(*channel); other != subscription_of_.end()) {
      error(actions, what + "already subscribed to it (subscription " + std::to_string(other->second) + ")");
    } else if (channel_of_.size() >= kMaxSubscriptions) {
      error(actions, what + "too many subscriptions (" + std::to_string(kMaxSubscriptions) + ")");
    } else {
      channel_of_[*id] = *channel;
      subscription_of_[*channel] = *id;
      actions.subscribed_channels.push_back(*channel);
    }
  }
}

void ClientState::unsubscribe(const nlohmann::json& message, Actions& actions) {
  const auto list = message.find("subscriptionIds");
  if (list == message.end() || !list->is_array()) {
    error(actions, "unsubscribe: expected \"subscriptionIds\": [N, ...]");
    return;
  }
  for (const json& value : *list) {
    const auto id = uint32_of(value);
    const auto it = id ? channel_of_.find(*id) : channel_of_.end();
    if (it == channel_of_.end()) {
      actions.statuses.push_back(
          {StatusLevel::kWarning, "unsubscribe: no subscription " + (id ? std::to_string(*id) : quoted(value.dump()))});
      continue;
    }
    subscription_of_.erase(it->second);
    channel_of_.erase(it);
  }
}

Actions ClientState::handle_binary(const std::string& data) const {
  Actions actions;
  if (data.empty()) {
    error(actions, "an empty binary message");
  } else if (data[0] == 1) {
    error(actions, "client message data refused: this server is read-only (no clientPublish capability)");
  } else if (data[0] == 2) {
    error(actions, "service call refused: this server offers no services");
  } else {
    error(actions, "unknown binary opcode " + std::to_string(static_cast<unsigned char>(data[0])));
  }
  return actions;
}

std::optional<std::uint32_t> ClientState::subscription_on(std::uint32_t channel) const {
  const auto it = subscription_of_.find(channel);
  if (it == subscription_of_.end()) return std::nullopt;
  return it->second;
}

}  // namespace mrlc::topic_tool::foxglove
