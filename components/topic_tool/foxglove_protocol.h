// The Foxglove WebSocket protocol (foxglove.websocket.v1) as mrlc_topic serve speaks it, without a socket:
// the server's messages as JSON text or binary frames, and a client's messages turned into what the server
// does. serve.cc carries them over websocketpp; tests/topic_tool/foxglove_protocol_test.cc checks them alone.
//
// Read-only on purpose: no capability is offered (no clientPublish, parameters, services, assets), so a
// client's advertise, publish or setParameters is answered with an error status and changes nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace mrlc::topic_tool::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";
/// Server binary opcode of messageData: opcode, subscription id (uint32 LE), timestamp ns (uint64 LE), payload.
inline constexpr std::uint8_t kMessageDataOpcode = 1;
inline constexpr std::size_t kMessageDataHeaderBytes = 1 + 4 + 8;

enum class StatusLevel { kInfo = 0, kWarning = 1, kError = 2 };

/// What a channel advertises: a DDS topic, its samples as CDR (with their 4-byte encapsulation header, as
/// run.mcap stores them), its type as an omgidl schema.
struct Channel {
  std::uint32_t id = 0;
  std::string topic;
  std::string schema_name;  ///< the DDS type name, e.g. mrlc::msg::JointState: the schema's root
  std::string schema;       ///< IDL text declaring it
};

std::string server_info(const std::string& name, const std::map<std::string, std::string>& metadata,
                        const std::string& session_id);
std::string advertise(const std::vector<Channel>& channels);
std::string status(StatusLevel level, const std::string& message);

/// A messageData frame: the 13-byte header then `size` payload bytes.
std::string message_data(std::uint32_t subscription_id, std::uint64_t timestamp_ns, const std::uint8_t* payload,
                         std::size_t size);

/// What the server is to do after one client message.
struct Actions {
  struct Status {
    StatusLevel level;
    std::string message;
  };
  std::vector<Status> statuses;                    ///< to send back to that client
  std::vector<std::uint32_t> subscribed_channels;  ///< channels this client now reads (a DDS reader is needed)
};

/// One client's subscriptions, changed only by the client's messages. Not thread-safe (the server's io thread).
class ClientState {
 public:
  /// A text frame. `channel_exists`: whether a channel id has been advertised.
  Actions handle_text(const std::string& text, const std::function<bool(std::uint32_t)>& channel_exists);
  /// A binary frame: client publishing and service calls, neither of which this server offers.
  Actions handle_binary(const std::string& data) const;

  /// The subscription id of this client on `channel`, if subscribed.
  std::optional<std::uint32_t> subscription_on(std::uint32_t channel) const;
  std::size_t subscription_count() const { return channel_of_.size(); }

  /// A client cannot make the server hold an unbounded number of subscriptions.
  static constexpr std::size_t kMaxSubscriptions = 4096;

 private:
  void subscribe(const nlohmann::json& message, const std::function<bool(std::uint32_t)>& channel_exists,
                 Actions& actions);
  void unsubscribe(const nlohmann::json& message, Actions& actions);

  std::map<std::uint32_t, std::uint32_t> channel_of_;       ///< subscription id -> channel id
  std::map<std::uint32_t, std::uint32_t> subscription_of_;  ///< channel id -> subscription id
};

}  // namespace mrlc::topic_tool::foxglove
