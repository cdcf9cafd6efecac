// participant.h -- thin RAII layer over the Fast DDS 2.9 DCPS API.
//
//   mrlc::dds::Participant   one DomainParticipant (+ one Publisher and one
//                            Subscriber), XML profiles loaded, types registered
//   mrlc::dds::Writer<P>     DataWriter for the fastddsgen type support P
//   mrlc::dds::Reader<P>     DataReader, optionally with a per-sample callback
//   wait_for_matched()       wait until endpoints have matched peers
//
// Every Fast DDS call made while setting up (pointer or ReturnCode_t result)
// is checked; failures throw mrlc::dds::DdsError naming the operation and its
// arguments. On the data path, Writer::write() reports failure as false.
//
// Ownership: the DomainParticipant and its Publisher/Subscriber/Topics live in
// a shared core. Participant, Writer and Reader each hold a reference to it, so
// handles may be destroyed in any order; the core calls
// delete_contained_entities() and delete_participant() when the last handle
// is gone. A Writer/Reader deletes its own DataWriter/DataReader when it is
// destroyed (a Reader does so before freeing its listener).
//
// Type objects: pass register<idl>Types() in
// ParticipantOptions::type_object_registrars (see there and
// cmake/strip_typeobject_registration.cmake for why).
//
// Threading: Reader callbacks run on a Fast DDS thread (transport reception or
// data-sharing listener). Keep them short; writing from inside a callback is
// fine (the ping-pong benchmark answers that way, the lowest-latency path).
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/rtps/common/Guid.h>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <optional>

#include "mrlc/dds/matched_set.h"
#include "mrlc/dds/security.h"

namespace mrlc::dds {

namespace fdds = eprosima::fastdds::dds;

/// Any failure of a Fast DDS call made by this library.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Which transports the participant uses.
enum class Transport {
  Profile,  ///< whatever the XML participant profile says (default: UDPv4 + SHM)
  Builtin,  ///< UDPv4 + shared memory, set in code (so that Network applies to the UDP part)
  UdpOnly,  ///< UDPv4 only (no shared memory segments in /dev/shm)
  ShmOnly,  ///< shared memory only (same host)
};

/// Which network interfaces the participant's UDP transport uses.
enum class Network {
  Any,   ///< every interface (Fast DDS's default): reachable from other hosts
  Host,  ///< loopback (127.0.0.1) and shared memory only: nothing outside this host reaches it
};

struct ParticipantOptions {
  std::uint32_t domain_id = 0;
  /// XML profiles file to load; empty: load nothing (profiles must already be
  /// loaded in this process, or only Fast DDS defaults are used).
  std::string profiles_file;
  /// Participant profile inside profiles_file.
  std::string participant_profile = "mrlc_participant";
  /// Participant name shown by discovery tools (the component role);
  /// empty keeps the profile's <name>.
  std::string name;
  Transport transport = Transport::Profile;
  /// Any unless $MRLC_DDS_NETWORK=host (set by mrlc_launch for a one-host deployment) says Host.
  Network network = Network::Any;
  /// DDS Security: authenticate with these files, encrypt as the governance says (security.h).
  std::optional<SecurityFiles> security;
  /// Lease duration of the participant [s] (how long remote participants keep it without hearing from
  /// it); 0 keeps the profile's.
  double lease_duration_s = 0;
  /// The participant's USER_DATA QoS, seen by every remote participant in discovery (peers.h).
  std::string user_data;
  /// register<idl>Types() of every IDL whose types this participant uses
  /// (declared in the generated <idl>TypeObject.h), e.g. {&registermrlcTypes}.
  /// Each runs once per process, before the DomainParticipant exists:
  /// Fast DDS 2.9's TypeObjectFactory must not be written while discovery
  /// threads read it (see cmake/strip_typeobject_registration.cmake).
  std::vector<void (*)()> type_object_registrars;
  /// Optional participant listener (not owned, must outlive the participant).
  /// Its discovery callbacks (on_publisher_discovery, ...) are always
  /// called; listener_mask selects the status callbacks it takes over.
  fdds::DomainParticipantListener* listener = nullptr;
  fdds::StatusMask listener_mask = fdds::StatusMask::none();
};

/// Default profiles file: $MRLC_DDS_PROFILES if set, else the installed one
/// (<directory of the program>/../share/mrlc/config/dds_profiles.xml) if it exists,
/// else the path compiled in by CMake (MRLC_DDS_PROFILES_DEFAULT, the source tree's config/ file).
std::string default_profiles_file();

/// Fast DDS ReturnCode_t as text, e.g. "PRECONDITION_NOT_MET".
std::string to_string(const eprosima::fastrtps::types::ReturnCode_t& rc);

namespace detail {
struct Core;
}

/// Something that can have matched peers: Writer or Reader.
class Endpoint {
 public:
  virtual ~Endpoint() = default;
  /// Number of currently matched remote (or local) peers.
  virtual int matched_count() const = 0;
  /// "writer 'mrlc/robot0/joint_state'" -- used in error messages.
  virtual std::string description() const = 0;
  /// The GUIDs of the remote endpoints matched now (their participant is the GUID's prefix).
  virtual std::vector<eprosima::fastrtps::rtps::GUID_t> matched_peers() const = 0;
  virtual const std::string& topic() const = 0;
  virtual bool is_writer() const = 0;
};

template <class PubSubT>
class Writer;
template <class PubSubT>
class Reader;

/// A DomainParticipant with one Publisher and one Subscriber.
class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();

  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  Participant(Participant&&) noexcept = default;
  Participant& operator=(Participant&&) noexcept = default;

  /// Register the fastddsgen type support PubSubT (idempotent). Done
  /// automatically by create_writer/create_reader. Throws if its TypeObject
  /// was not registered by ParticipantOptions::type_object_registrars.
  template <class PubSubT>
  void register_type();

  /// DataWriter on `topic` using the XML data_writer profile `profile`.
  /// `tweak`, if given, edits the profile's QoS before creation
  /// (experiments only; the XML stays the reference).
  template <class PubSubT>
  Writer<PubSubT> create_writer(const std::string& topic, const std::string& profile,
                                std::function<void(fdds::DataWriterQos&)> tweak = {});

  /// DataReader on `topic` using the XML data_reader profile `profile`.
  /// With a callback, every valid sample is taken and handed to it from a
  /// Fast DDS thread; without one, use Reader::take().
  template <class PubSubT>
  Reader<PubSubT> create_reader(
      const std::string& topic, const std::string& profile,
      std::function<void(const typename PubSubT::type&, const fdds::SampleInfo&)> on_sample = {},
      std::function<void(fdds::DataReaderQos&)> tweak = {});

  fdds::DomainParticipant* native() const;
  fdds::Publisher* publisher() const;
  fdds::Subscriber* subscriber() const;
  std::uint32_t domain_id() const;

 private:
  void register_type_support(fdds::TypeSupport type);
  std::shared_ptr<detail::Core> core_;
};

/// Result of wait_for_matched().
struct MatchResult {
  bool ok = false;
  std::vector<std::string> missing;  ///< descriptions of unmatched endpoints
  std::string message() const;       ///< "" or "not matched after 5000 ms: ..."
  std::chrono::milliseconds waited{0};
};

/// Wait until every endpoint has at least `min_matches` matched peers, or the
/// timeout expires. Polls the matched status every 5 ms.
MatchResult wait_for_matched(const std::vector<const Endpoint*>& endpoints, std::chrono::milliseconds timeout,
                             int min_matches = 1);

/// Same, but throws DdsError listing the missing endpoints on timeout.
void require_matched(const std::vector<const Endpoint*>& endpoints, std::chrono::milliseconds timeout,
                     int min_matches = 1);

// ---------------------------------------------------------------------------
// Implementation details shared with the templates below.
namespace detail {

/// Non-template helpers implemented in participant.cc.
fdds::DataWriter* create_datawriter(Core& core, const std::string& topic, const std::string& type_name,
                                    const std::string& profile, fdds::DataWriterListener* listener,
                                    const std::function<void(fdds::DataWriterQos&)>& tweak);
fdds::DataReader* create_datareader(Core& core, const std::string& topic, const std::string& type_name,
                                    const std::string& profile, fdds::DataReaderListener* listener, bool data_available,
                                    const std::function<void(fdds::DataReaderQos&)>& tweak);
void delete_datawriter(Core& core, fdds::DataWriter* writer) noexcept;
void delete_datareader(Core& core, fdds::DataReader* reader) noexcept;
bool is_type_registered(const Core& core, const std::string& type_name);

/// std::chrono duration -> Fast DDS Duration_t (negative clamps to zero).
inline eprosima::fastrtps::Duration_t to_duration(std::chrono::nanoseconds d) {
  if (d.count() < 0) {
    d = std::chrono::nanoseconds(0);
  }
  const auto secs = std::chrono::duration_cast<std::chrono::seconds>(d);
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(secs.count()),
                                        static_cast<std::uint32_t>((d - secs).count()));
}

}  // namespace detail

/// Typed DataWriter handle (move-only).
template <class PubSubT>
class Writer final : public Endpoint {
 public:
  using Sample = typename PubSubT::type;

  /// Keeps the matched readers.
  class Listener final : public fdds::DataWriterListener {
   public:
    void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& status) override {
      matched.update(status.last_subscription_handle, status.current_count_change, status.current_count);
    }
    MatchedSet matched;
  };

  Writer(std::shared_ptr<detail::Core> core, fdds::DataWriter* writer, std::string topic,
         std::unique_ptr<Listener> listener)
      : core_(std::move(core)), listener_(std::move(listener)), writer_(writer), topic_(std::move(topic)) {}
  ~Writer() override { reset(); }

  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  Writer(Writer&& other) noexcept { *this = std::move(other); }
  Writer& operator=(Writer&& other) noexcept {
    if (this != &other) {
      reset();
      core_ = std::move(other.core_);
      listener_ = std::move(other.listener_);
      writer_ = std::exchange(other.writer_, nullptr);
      topic_ = std::move(other.topic_);
    }
    return *this;
  }

  /// Publish one sample. False when Fast DDS refused it (e.g. reliable
  /// writer blocked longer than max_blocking_time): the caller must say
  /// what that means for its loop (Node::publish counts and logs it).
  [[nodiscard]] bool write(const Sample& sample) {
    // DataWriter::write takes void* but does not modify the sample.
    return writer_->write(const_cast<Sample*>(&sample));
  }

  /// Block until all matched reliable readers acknowledged every sample.
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) {
    return writer_->wait_for_acknowledgments(detail::to_duration(timeout)) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

  int matched_count() const override {
    fdds::PublicationMatchedStatus st;
    if (writer_ == nullptr ||
        writer_->get_publication_matched_status(st) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      return 0;
    }
    return st.current_count;
  }

  std::string description() const override { return "writer '" + topic_ + "'"; }
  bool is_writer() const override { return true; }
  std::vector<eprosima::fastrtps::rtps::GUID_t> matched_peers() const override {
    return listener_ ? listener_->matched.snapshot() : std::vector<eprosima::fastrtps::rtps::GUID_t>{};
  }
  const std::string& topic() const override { return topic_; }
  fdds::DataWriter* native() const { return writer_; }

 private:
  void reset() noexcept {
    if (writer_ != nullptr && core_) {
      detail::delete_datawriter(*core_, writer_);
    }
    writer_ = nullptr;
    listener_.reset();
    core_.reset();
  }

  std::shared_ptr<detail::Core> core_;
  std::unique_ptr<Listener> listener_;
  fdds::DataWriter* writer_ = nullptr;
  std::string topic_;
};

/// Typed DataReader handle (move-only).
template <class PubSubT>
class Reader final : public Endpoint {
 public:
  using Sample = typename PubSubT::type;
  using Callback = std::function<void(const Sample&, const fdds::SampleInfo&)>;

  /// Listener keeping the matched writers and, with a callback, taking every sample and handing valid
  /// ones to it.
  class Listener final : public fdds::DataReaderListener {
   public:
    explicit Listener(Callback cb) : cb_(std::move(cb)) {}

    void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& status) override {
      matched.update(status.last_publication_handle, status.current_count_change, status.current_count);
    }
    MatchedSet matched;
    std::atomic<bool> closing{false};
    bool has_callback() const { return static_cast<bool>(cb_); }

    void on_data_available(fdds::DataReader* reader) override {
      // Fast DDS calls this under the reader's own lock in practice;
      // the (uncontended) mutex makes the reused buffer safe anyway.
      std::lock_guard<std::mutex> lock(mutex_);
      fdds::SampleInfo info;
      // closing: the Reader is being destroyed; under a flood of samples (a stranger writing every
      // 2 ms) this loop would otherwise never return, and the deletion that waits for it never end.
      while (!closing.load(std::memory_order_relaxed) &&
             reader->take_next_sample(&sample_, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) {
          cb_(sample_, info);
        }
      }
    }

   private:
    Callback cb_;
    std::mutex mutex_;
    Sample sample_;  // reused: no allocation per sample for plain types
  };

  Reader(std::shared_ptr<detail::Core> core, fdds::DataReader* reader, std::string topic,
         std::unique_ptr<Listener> listener)
      : core_(std::move(core)), listener_(std::move(listener)), reader_(reader), topic_(std::move(topic)) {}
  ~Reader() override { reset(); }

  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  Reader(Reader&& other) noexcept { *this = std::move(other); }
  Reader& operator=(Reader&& other) noexcept {
    if (this != &other) {
      reset();
      core_ = std::move(other.core_);
      listener_ = std::move(other.listener_);
      reader_ = std::exchange(other.reader_, nullptr);
      topic_ = std::move(other.topic_);
    }
    return *this;
  }

  /// Take the next valid sample, if any (non-blocking). Skips samples
  /// without data (instance state changes).
  bool take(Sample& out, fdds::SampleInfo* info_out = nullptr) {
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&out, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        if (info_out != nullptr) {
          *info_out = info;
        }
        return true;
      }
    }
    return false;
  }

  /// Wait until an unread sample is available (for readers without callback).
  bool wait_for_data(std::chrono::nanoseconds timeout) {
    return reader_->wait_for_unread_message(detail::to_duration(timeout));
  }

  int matched_count() const override {
    fdds::SubscriptionMatchedStatus st;
    if (reader_ == nullptr ||
        reader_->get_subscription_matched_status(st) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      return 0;
    }
    return st.current_count;
  }

  std::string description() const override { return "reader '" + topic_ + "'"; }
  bool is_writer() const override { return false; }
  std::vector<eprosima::fastrtps::rtps::GUID_t> matched_peers() const override {
    return listener_ ? listener_->matched.snapshot() : std::vector<eprosima::fastrtps::rtps::GUID_t>{};
  }
  const std::string& topic() const override { return topic_; }
  fdds::DataReader* native() const { return reader_; }

 private:
  void reset() noexcept {
    // The DataReader goes first: afterwards no callback can reach listener_.
    if (reader_ != nullptr && core_) {
      if (listener_) {
        listener_->closing = true;
      }
      reader_->set_listener(nullptr, fdds::StatusMask::none());
      detail::delete_datareader(*core_, reader_);
    }
    reader_ = nullptr;
    listener_.reset();
    core_.reset();
  }

  std::shared_ptr<detail::Core> core_;
  std::unique_ptr<Listener> listener_;
  fdds::DataReader* reader_ = nullptr;
  std::string topic_;
};

// ---------------------------------------------------------------------------
// Participant templates

template <class PubSubT>
void Participant::register_type() {
  fdds::TypeSupport type(new PubSubT());
  if (!detail::is_type_registered(*core_, type.get_type_name())) {
    register_type_support(std::move(type));
  }
}

template <class PubSubT>
Writer<PubSubT> Participant::create_writer(const std::string& topic, const std::string& profile,
                                           std::function<void(fdds::DataWriterQos&)> tweak) {
  register_type<PubSubT>();
  const std::string type_name = PubSubT().getName();
  auto listener = std::make_unique<typename Writer<PubSubT>::Listener>();
  fdds::DataWriter* w = detail::create_datawriter(*core_, topic, type_name, profile, listener.get(), tweak);
  return Writer<PubSubT>(core_, w, topic, std::move(listener));
}

template <class PubSubT>
Reader<PubSubT> Participant::create_reader(
    const std::string& topic, const std::string& profile,
    std::function<void(const typename PubSubT::type&, const fdds::SampleInfo&)> on_sample,
    std::function<void(fdds::DataReaderQos&)> tweak) {
  register_type<PubSubT>();
  const std::string type_name = PubSubT().getName();
  auto listener = std::make_unique<typename Reader<PubSubT>::Listener>(std::move(on_sample));
  fdds::DataReader* r =
      detail::create_datareader(*core_, topic, type_name, profile, listener.get(), listener->has_callback(), tweak);
  return Reader<PubSubT>(core_, r, topic, std::move(listener));
}

}  // namespace mrlc::dds
