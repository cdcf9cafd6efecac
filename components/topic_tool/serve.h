// mrlc_topic serve: a live view of a domain's mrlc/* topics in Foxglove, over its WebSocket protocol
// (foxglove.websocket.v1; the messages in foxglove_protocol.h, the socket in serve.cc).
#pragma once

#include <cstddef>
#include <string>

#include "session.h"

namespace mrlc::topic_tool {

struct ServeOptions {
  std::string address = "127.0.0.1";  ///< only this host unless told otherwise
  int port = 8765;                    ///< Foxglove's default
  /// Bytes a client may have waiting in the server; a frame beyond that is dropped for it, and counted.
  std::size_t client_queue_bytes = 4u << 20;
  /// SO_SNDBUF of each client's socket (0: the system's, which on Linux grows to several MiB): what a
  /// stalled client can have waiting in the kernel besides its queue here.
  std::size_t socket_send_buffer_bytes = 0;
  std::size_t max_clients = 16;
  double status_period_s = 2.0;  ///< how often drops are reported (status messages and stderr)
  /// Given by mrlc_launch to its roles: with it, only that robot's topics (mrlc/robot<R>/*) are served.
  int robot_id = -1;
};

/// Largest client message accepted: the client's JSON requests are small; a larger frame closes the
/// connection (1009, message too big) before it is buffered whole.
inline constexpr std::size_t kMaxClientMessageBytes = 1u << 20;
/// What the DDS listeners may hand to the server's io thread before it has taken it: beyond, samples are
/// dropped at the hand-off (counted, reported to every client), never waited for.
inline constexpr std::size_t kHandoffBytes = 64u << 20;

int run_serve(const Options& o, const ServeOptions& s);

}  // namespace mrlc::topic_tool
