// mrlc_topic serve: a Foxglove WebSocket server (websocketpp over standalone asio) on a DDS domain.
//
// Threads and who owns what:
//   main thread  discovery polling: advertises each new mrlc/* topic (a channel), creates a topic's DDS
//                reader once a client subscribes to it (none before: an unwatched domain costs nothing but
//                discovery), stops everything on SIGINT/SIGTERM.
//   DDS threads  a reader's listener copies each sample into the hand-off queue and returns: it never
//                waits for the io thread or a client (a full queue drops, and counts).
//   io thread    websocketpp and every client's state: takes the hand-off queue, sends each sample to the
//                clients subscribed to its channel unless a client's send buffer is over its bound (then it
//                is dropped for that client and counted), answers the clients' requests, reports drops.

#include "serve.h"

#include <fnmatch.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <future>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "foxglove_protocol.h"
#include "idl_text.h"
#include "raw_type.h"
#include "record.h"
#include "type_text.h"

namespace mrlc::topic_tool {

namespace {

namespace fox = foxglove;
using WsServer = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;
using SystemClock = std::chrono::system_clock;

std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(SystemClock::now().time_since_epoch()).count());
}

void say(const std::string& line) { std::cerr << ("mrlc_topic: " + line + "\n") << std::flush; }

struct Sample {
  std::uint32_t channel = 0;
  std::uint64_t receive_ns = 0;
  std::vector<std::uint8_t> bytes;  ///< encapsulation header and CDR, as the writer sent it
};

/// DDS listeners -> io thread. Bounded in bytes: push never blocks beyond the mutex of a deque swap.
class Handoff {
 public:
  Handoff(std::size_t max_bytes, std::function<void()> wake) : max_bytes_(max_bytes), wake_(std::move(wake)) {}

  void push(Sample&& sample) {
    bool was_empty = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (bytes_ + sample.bytes.size() > max_bytes_) {
        ++dropped_;
        return;
      }
      was_empty = queue_.empty();
      bytes_ += sample.bytes.size();
      queue_.push_back(std::move(sample));
    }
    if (was_empty) wake_();  // one wake-up per batch: the io thread takes all that is there
  }

  std::deque<Sample> take() {
    std::deque<Sample> out;
    std::lock_guard<std::mutex> lock(mutex_);
    out.swap(queue_);
    bytes_ = 0;
    return out;
  }

  std::uint64_t dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

 private:
  mutable std::mutex mutex_;
  std::deque<Sample> queue_;
  std::size_t bytes_ = 0;
  std::uint64_t dropped_ = 0;
  const std::size_t max_bytes_;
  const std::function<void()> wake_;
};

class ServeListener final : public fdds::DataReaderListener {
 public:
  ServeListener(Handoff& handoff, std::uint32_t channel, std::string topic)
      : handoff_(handoff), channel_(channel), topic_(std::move(topic)) {}

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    RawSample sample;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      handoff_.push(Sample{channel_, now_ns(), std::move(sample.bytes)});
      sample.bytes = {};
    }
  }
  /// The line `mrlc_topic record` prints too (tests/mcap/recording_gate.sh waits for it).
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& status) override {
    if (status.current_count_change <= 0) return;
    say("matched " + topic_ + " (" + std::to_string(status.current_count) + " writer" +
        (status.current_count == 1 ? ")" : "s)"));
  }

 private:
  Handoff& handoff_;
  const std::uint32_t channel_;
  const std::string topic_;
};

std::string describe_close(const WsServer::connection_ptr& con) {
  std::ostringstream out;
  out << "code " << con->get_local_close_code();
  if (!con->get_local_close_reason().empty()) out << " (" << con->get_local_close_reason() << ")";
  if (con->get_ec()) out << ", " << con->get_ec().message();
  return out.str();
}

/// The websocketpp server and every client: touched on its io thread only, except where said.
class Server {
 public:
  Server(const Options& o, const ServeOptions& s)
      : s_(s), handoff_(kHandoffBytes, [this] { asio::post(ws_.get_io_service(), [this] { deliver(); }); }) {
    session_id_ = std::to_string(now_ns());
    metadata_["domain"] = std::to_string(o.domain);
    metadata_["readOnly"] = "true";
    ws_.clear_access_channels(websocketpp::log::alevel::all);
    ws_.clear_error_channels(websocketpp::log::elevel::all);  // our own lines say what matters
    ws_.set_error_channels(websocketpp::log::elevel::fatal);
    ws_.init_asio();
    ws_.set_reuse_addr(true);
    ws_.set_max_message_size(kMaxClientMessageBytes);
    ws_.set_max_http_body_size(kMaxClientMessageBytes);
    ws_.set_listen_backlog(16);
    ws_.set_socket_init_handler([this](Handle, asio::ip::tcp::socket& socket) {
      asio::error_code ignored;
      socket.set_option(asio::ip::tcp::no_delay(true), ignored);  // small frames go out as they come
      if (s_.socket_send_buffer_bytes > 0)
        socket.set_option(asio::socket_base::send_buffer_size(static_cast<int>(s_.socket_send_buffer_bytes)), ignored);
    });
    ws_.set_validate_handler([this](Handle h) { return validate(h); });
    ws_.set_open_handler([this](Handle h) { guarded([&] { open(h); }); });
    ws_.set_close_handler([this](Handle h) { guarded([&] { closed(h, false); }); });
    ws_.set_fail_handler([this](Handle h) { guarded([&] { closed(h, true); }); });
    ws_.set_message_handler([this](Handle h, WsServer::message_ptr m) { guarded([&] { message(h, m); }); });

    asio::error_code ec;
    const asio::ip::address address = asio::ip::make_address(s.address, ec);
    if (ec) fail(2, "--address '" + s.address + "': not an IP address (" + ec.message() + ")");
    websocketpp::lib::error_code listen_error;
    ws_.listen(asio::ip::tcp::endpoint(address, static_cast<unsigned short>(s.port)), listen_error);
    if (listen_error) {
      fail(1, "cannot listen on " + s.address + ":" + std::to_string(s.port) + ": " + listen_error.message());
    }
    ws_.start_accept(listen_error);
    if (listen_error) fail(1, "cannot accept connections: " + listen_error.message());
  }

  /// Runs the io thread until stop().
  void start() {
    schedule_report();
    io_thread_ = std::thread([this] {
      for (;;) {
        try {
          ws_.run();
          return;
        } catch (const std::exception& e) {  // a handler's bug must not end the server: log, go on
          say(std::string("io thread: ") + e.what());
        }
      }
    });
  }

  /// Closes every connection (going away), waits up to `grace` for the close handshakes, then stops.
  void stop(std::chrono::milliseconds grace) {
    asio::post(ws_.get_io_service(), [this] {
      stopping_ = true;
      report_timer_.reset();
      websocketpp::lib::error_code ignored;
      ws_.stop_listening(ignored);
      for (auto& [handle, client] : clients_) ws_.close(handle, websocketpp::close::status::going_away, "", ignored);
    });
    const auto deadline = std::chrono::steady_clock::now() + grace;
    while (!ws_.stopped() && std::chrono::steady_clock::now() < deadline) {
      if (clients_count_.load() == 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ws_.stop();  // whatever is left (a stalled client's close handshake)
    if (io_thread_.joinable()) io_thread_.join();
  }

  Handoff& handoff() { return handoff_; }

  /// From the main thread: a new channel, advertised to every client.
  void add_channel(fox::Channel channel) {
    asio::post(ws_.get_io_service(), [this, c = std::move(channel)]() mutable {
      guarded([&] {
        const std::string text = fox::advertise({c});
        channels_[c.id] = std::move(c);
        for (auto& [handle, client] : clients_) send_text(handle, text);
      });
    });
  }

  /// From the main thread: the channels some client has subscribed to since the last call.
  std::set<std::uint32_t> take_wanted() {
    std::lock_guard<std::mutex> lock(wanted_mutex_);
    std::set<std::uint32_t> out;
    out.swap(wanted_);
    return out;
  }

 private:
  struct Client {
    std::string name;  ///< its address and port
    fox::ClientState state;
    std::uint64_t sent = 0;
    std::uint64_t dropped = 0;
    std::uint64_t dropped_reported = 0;
  };

  template <class F>
  void guarded(F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      say(std::string("error in a client handler: ") + e.what());
    }
  }

  bool validate(Handle h) {
    WsServer::connection_ptr con = ws_.get_con_from_hdl(h);
    if (stopping_) return false;
    if (clients_.size() >= s_.max_clients) {
      say("refused a client from " + con->get_remote_endpoint() + ": " + std::to_string(s_.max_clients) +
          " clients already (--max-clients)");
      con->set_status(websocketpp::http::status_code::service_unavailable);
      return false;
    }
    for (const std::string& p : con->get_requested_subprotocols()) {
      if (p == fox::kSubprotocol) {
        con->select_subprotocol(p);
        return true;
      }
    }
    say("refused a client from " + con->get_remote_endpoint() + ": it does not speak " + fox::kSubprotocol);
    con->set_status(websocketpp::http::status_code::bad_request);
    return false;
  }

  void open(Handle h) {
    WsServer::connection_ptr con = ws_.get_con_from_hdl(h);
    Client& client = clients_[h];
    client.name = con->get_remote_endpoint();
    clients_count_ = clients_.size();
    say("client " + client.name + " connected (" + std::to_string(clients_.size()) + " now)");
    send_text(h, fox::server_info("mrlc_topic serve", metadata_, session_id_));
    if (!channels_.empty()) {
      std::vector<fox::Channel> all;
      for (const auto& [id, c] : channels_) all.push_back(c);
      send_text(h, fox::advertise(all));
    }
  }

  void closed(Handle h, bool failed) {
    const auto it = clients_.find(h);
    WsServer::connection_ptr con = ws_.get_con_from_hdl(h);
    if (it == clients_.end()) {
      // The accept pending at stop fails too ("Operation aborted"): not worth a line.
      if (failed && !stopping_)
        say("a connection from " + con->get_remote_endpoint() + " failed: " + con->get_ec().message());
      return;
    }
    const Client& c = it->second;
    say("client " + c.name + " gone: " + describe_close(con) + "; " + std::to_string(c.sent) + " messages sent, " +
        std::to_string(c.dropped) + " dropped");
    clients_.erase(it);
    clients_count_ = clients_.size();
  }

  void message(Handle h, const WsServer::message_ptr& m) {
    const auto it = clients_.find(h);
    if (it == clients_.end()) return;
    fox::ClientState& state = it->second.state;
    const fox::Actions actions =
        m->get_opcode() == websocketpp::frame::opcode::text
            ? state.handle_text(m->get_payload(), [this](std::uint32_t id) { return channels_.count(id) != 0; })
            : state.handle_binary(m->get_payload());
    for (const fox::Actions::Status& status : actions.statuses) {
      if (status.level == fox::StatusLevel::kError) say("client " + it->second.name + ": " + status.message);
      send_text(h, fox::status(status.level, status.message));
    }
    if (!actions.subscribed_channels.empty()) {
      std::lock_guard<std::mutex> lock(wanted_mutex_);
      wanted_.insert(actions.subscribed_channels.begin(), actions.subscribed_channels.end());
    }
  }

  /// Control messages are never dropped: they are few (one status a period at most, unasked).
  void send_text(Handle h, const std::string& text) {
    websocketpp::lib::error_code ignored;
    ws_.send(h, text, websocketpp::frame::opcode::text, ignored);
  }

  /// The samples handed over so far, to every client subscribed to their channel that has room for them.
  void deliver() {
    std::deque<Sample> samples = handoff_.take();
    if (stopping_) return;
    for (const Sample& sample : samples) {
      for (auto& [handle, client] : clients_) {
        const std::optional<std::uint32_t> subscription = client.state.subscription_on(sample.channel);
        if (!subscription) continue;
        websocketpp::lib::error_code ec;
        WsServer::connection_ptr con = ws_.get_con_from_hdl(handle, ec);
        if (ec || con->get_state() != websocketpp::session::state::open) continue;
        const std::size_t frame_bytes = fox::kMessageDataHeaderBytes + sample.bytes.size();
        if (con->get_buffered_amount() + frame_bytes > s_.client_queue_bytes) {
          ++client.dropped;  // it reads slower than the topics come: it misses this one, nobody waits
          continue;
        }
        const std::string frame =
            fox::message_data(*subscription, sample.receive_ns, sample.bytes.data(), sample.bytes.size());
        if (!con->send(frame.data(), frame.size(), websocketpp::frame::opcode::binary)) ++client.sent;
      }
    }
  }

  /// Every status period: each client that lost messages since the last report is told (and stderr says it).
  void schedule_report() {
    report_timer_ = std::make_unique<asio::steady_timer>(ws_.get_io_service());
    report_timer_->expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(s_.status_period_s)));
    report_timer_->async_wait([this](const asio::error_code& ec) {
      if (ec || stopping_) return;
      guarded([&] { report(); });
      schedule_report();
    });
  }

  void report() {
    const std::uint64_t handoff_dropped = handoff_.dropped();
    const bool handoff_news = handoff_dropped > handoff_reported_;
    if (handoff_news) {
      say(std::to_string(handoff_dropped - handoff_reported_) + " samples dropped at the hand-off from DDS (" +
          std::to_string(handoff_dropped) + " in all): the server's io thread fell behind");
    }
    for (auto& [handle, client] : clients_) {
      if (client.dropped > client.dropped_reported) {
        const std::string text = std::to_string(client.dropped - client.dropped_reported) +
                                 " messages dropped for this client since the last report (" +
                                 std::to_string(client.dropped) + " in all, " + std::to_string(client.sent) +
                                 " sent): it reads slower than the topics come (queue bound " +
                                 std::to_string(s_.client_queue_bytes) + " bytes)";
        say("client " + client.name + ": " + text);
        send_text(handle, fox::status(fox::StatusLevel::kWarning, text));
        client.dropped_reported = client.dropped;
      }
      if (handoff_news) {
        send_text(handle, fox::status(fox::StatusLevel::kWarning,
                                      std::to_string(handoff_dropped) +
                                          " samples dropped in the server before any client (it fell behind)"));
      }
    }
    handoff_reported_ = handoff_dropped;
  }

  const ServeOptions& s_;
  WsServer ws_;
  Handoff handoff_;
  std::thread io_thread_;
  std::unique_ptr<asio::steady_timer> report_timer_;
  std::string session_id_;
  std::map<std::string, std::string> metadata_;
  std::map<Handle, Client, std::owner_less<Handle>> clients_;
  std::atomic<std::size_t> clients_count_{0};
  std::map<std::uint32_t, fox::Channel> channels_;
  bool stopping_ = false;
  std::uint64_t handoff_reported_ = 0;
  std::mutex wanted_mutex_;
  std::set<std::uint32_t> wanted_;
};

/// The schema of `type_name`: idl/mrlc.idl (built in) when it declares it, else the writers' complete TypeObject.
std::optional<std::string> schema_of(const std::string& type_name, DiscoveryListener& listener) {
  static const std::vector<std::pair<std::string, std::string>> builtin{{"idl/mrlc.idl", kMrlcIdlText}};
  if (auto idl = idl_declaring(builtin, type_name)) return idl;
  const std::optional<types::TypeObject> object = listener.type_object(type_name);
  if (!object) return std::nullopt;
  const TypeDescription d = describe_type(type_name, &*object);
  if (!d.is_struct || !d.unresolved_members.empty()) return std::nullopt;
  return d.idl;
}

struct Topic {
  fox::Channel channel;
  std::string type_name;
  bool reading = false;
};

/// The DDS side, on the main thread: channels for new topics, readers for subscribed ones. Members in the
/// order they are made: the participant after the listeners it calls, so that it goes before them.
class Bridge {
 public:
  Bridge(const Options& o, const ServeOptions& s) : o_(o), s_(s), server_(o, s), session_(o, listener_) {
    pattern_ = s.robot_id >= 0 ? "mrlc/robot" + std::to_string(s.robot_id) + "/*" : "mrlc/*";
  }

  void run_until_stopped() {
    server_.start();
    say("serving domain " + std::to_string(o_.domain) + " (" + pattern_ + ") to Foxglove at ws://" + s_.address + ":" +
        std::to_string(s_.port));
    while (!stop_requested()) {
      advertise_new_topics();
      start_wanted_readers();
      wait_for_stop_until(Clock::now() + std::chrono::milliseconds(50));
    }
    session_.delete_reader();  // no listener is called after this: nothing more is handed over
    server_.stop(std::chrono::milliseconds(2000));
    say("stopped");
  }

 private:
  void advertise_new_topics() {
    const DiscoverySnapshot snapshot = listener_.snapshot();
    for (const std::string& topic : snapshot.topics()) {
      if (known_.count(topic) || fnmatch(pattern_.c_str(), topic.c_str(), 0) != 0 || !has_writer(snapshot, topic))
        continue;
      const std::string type_name = type_name_of(snapshot.endpoints_of(topic));
      const std::optional<std::string> schema = schema_of(type_name, listener_);
      if (!schema) {
        if (unschemed_.insert(topic).second)
          say(topic + " [" + type_name +
              "]: no schema (not in idl/mrlc.idl, no complete TypeObject yet): not advertised");
        continue;
      }
      Topic t;
      t.channel.id = next_channel_++;
      t.channel.topic = topic;
      t.channel.schema_name = type_name;
      t.channel.schema = *schema;
      t.type_name = type_name;
      say("channel " + std::to_string(t.channel.id) + ": " + topic + " [" + type_name + "]");
      server_.add_channel(t.channel);
      by_channel_[t.channel.id] = topic;
      known_.emplace(topic, std::move(t));
    }
  }

  /// A reader per channel, made once the first client subscribes, kept after (another may come back).
  void start_wanted_readers() {
    for (const std::uint32_t channel : server_.take_wanted()) {
      const auto name = by_channel_.find(channel);
      if (name == by_channel_.end()) continue;
      Topic& t = known_.at(name->second);
      if (t.reading) continue;
      const std::vector<EndpointInfo> endpoints = listener_.snapshot().endpoints_of(t.channel.topic);
      // As record: the writers' reliability and durability, so a subscriber sees what a recording would.
      const ReaderSetup setup = reader_setup(endpoints, ReaderChoice{"auto", "auto", 5000});
      listeners_.push_back(std::make_unique<ServeListener>(server_.handoff(), channel, t.channel.topic));
      session_.create_reader(t.channel.topic, fdds::TypeSupport(new RawType(t.type_name, 1024)), setup.qos,
                             setup.partitions, listeners_.back().get());
      t.reading = true;
    }
  }

  const Options& o_;
  const ServeOptions& s_;
  std::string pattern_;
  DiscoveryListener listener_;
  Server server_;  // listens before the domain is joined: a port in use fails at once
  std::vector<std::unique_ptr<ServeListener>> listeners_;
  Session session_;
  std::map<std::string, Topic> known_;
  std::map<std::uint32_t, std::string> by_channel_;
  std::set<std::string> unschemed_;
  std::uint32_t next_channel_ = 1;
};

}  // namespace

int run_serve(const Options& o, const ServeOptions& s) {
  Bridge bridge(o, s);
  bridge.run_until_stopped();
  return 0;
}

}  // namespace mrlc::topic_tool
