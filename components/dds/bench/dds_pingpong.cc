// dds_pingpong -- round-trip time of a small sample through an XML QoS profile.
//
// Two processes:
//     dds_pingpong --role pong --domain 42 &
//     dds_pingpong --role ping --domain 42 --samples 20000 --profile lockstep
//
// ping writes on "mrlc/bench/ping" and reads "mrlc/bench/pong"; pong answers
// every sample from inside on_data_available (the fastest way to answer).
// ping takes the receive timestamp inside its own on_data_available, so the
// RTT does not include the wake-up of ping's main thread. Both sides use the
// data_writer profile "<profile>_writer" and the data_reader profile
// "<profile>_reader" of the XML file, i.e. exactly the lockstep QoS when
// --profile lockstep (the default).
//
// With --keystore DIR (a keystore of deploy/keys) both sides use DDS Security as a
// deployment does: ping authenticates as enclave robot0/servo and pong as
// robot0/plant, and since their permissions allow only their roles' topics,
// ping writes on "mrlc/robot0/servo_command" and reads "mrlc/robot0/joint_state"
// (pong the reverse), with the sample type of --type (permissions do not check
// types).
//
// Sample `trial` carries the phase (0 warm-up, 1 measured, 2 stop); `step`
// is the sequence number.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include <mrlc/dds/participant.h>
#include <mrlc/dds/security.h>
#include <mrlc/dds/topics.h>
#include <mrlc_bench_idl/benchPubSubTypes.h>
#include <mrlc_bench_idl/benchTypeObject.h>
#include <mrlc_idl/mrlcPubSubTypes.h>
#include <mrlc_idl/mrlcTypeObject.h>

#include "rtt_report.h"

namespace {

using clock_type = std::chrono::steady_clock;
namespace fdds = eprosima::fastdds::dds;

constexpr std::uint32_t kPhaseWarmup = 0;
constexpr std::uint32_t kPhaseMeasure = 1;
constexpr std::uint32_t kPhaseStop = 2;

const char* const kPingTopic = "mrlc/bench/ping";
const char* const kPongTopic = "mrlc/bench/pong";

struct Options {
  std::string role;
  std::uint32_t domain = 170;  // a private domain, not the deployment's 0
  std::uint32_t samples = 10000;
  std::uint32_t warmup = 500;
  std::string profile = "lockstep";
  std::string profiles_file;
  std::string type = "ping";
  std::string transport = "profile";
  std::string data_sharing = "profile";
  std::uint32_t interval_us = 0;
  double timeout_s = 10.0;
  std::string json;
  std::string keystore;  // empty: unsecured
};

/// The topic ping writes (pong reads).
std::string ping_topic(const Options& o) {
  return o.keystore.empty() ? kPingTopic : mrlc::dds::topic_name(0, mrlc::dds::topics::kServoCommand);
}

/// The topic pong writes (ping reads).
std::string pong_topic(const Options& o) {
  return o.keystore.empty() ? kPongTopic : mrlc::dds::topic_name(0, mrlc::dds::topics::kJointState);
}

mrlc::dds::Participant make_participant(const Options& o) {
  mrlc::dds::ParticipantOptions po;
  po.domain_id = o.domain;
  po.profiles_file = o.profiles_file;
  po.name = "dds_pingpong_" + o.role;
  po.type_object_registrars = {&registermrlcTypes, &registerbenchTypes};
  if (o.transport == "udp") {
    po.transport = mrlc::dds::Transport::UdpOnly;
  } else if (o.transport == "shm") {
    po.transport = mrlc::dds::Transport::ShmOnly;
  }
  if (!o.keystore.empty()) {
    po.security =
        mrlc::dds::keystore_files(o.keystore, mrlc::dds::enclave_name(0, o.role == "ping" ? "servo" : "plant"));
  }
  return mrlc::dds::Participant(po);
}

/// Optional override of the profile's data-sharing kind (experiments).
template <class Qos>
std::function<void(Qos&)> data_sharing_tweak(const Options& o) {
  if (o.data_sharing == "profile") {
    return {};
  }
  return [kind = o.data_sharing](Qos& qos) {
    if (kind == "off") {
      qos.data_sharing().off();
    } else if (kind == "on") {
      // The directory argument is unused by Fast DDS 2.9; the API asks
      // for a non-empty one.
      qos.data_sharing().on(".");
    } else {
      qos.data_sharing().automatic();
    }
  };
}

// ------------------------------------------------------------------- pong
template <class PubSubT>
int run_pong(const Options& o) {
  using Sample = typename PubSubT::type;
  auto participant = make_participant(o);

  auto writer = participant.template create_writer<PubSubT>(pong_topic(o), o.profile + "_writer",
                                                            data_sharing_tweak<fdds::DataWriterQos>(o));

  std::mutex m;
  std::condition_variable cv;
  bool stop = false;
  std::atomic<std::uint64_t> answered{0};
  std::atomic<std::int64_t> last_rx_ns{clock_type::now().time_since_epoch().count()};

  auto reader = participant.template create_reader<PubSubT>(
      ping_topic(o), o.profile + "_reader",
      [&](const Sample& s, const fdds::SampleInfo&) {
        (void)writer.write(s);  // echo unchanged, from the reception thread (a lost echo: a lost round trip)
        answered.fetch_add(1, std::memory_order_relaxed);
        last_rx_ns.store(clock_type::now().time_since_epoch().count(), std::memory_order_relaxed);
        if (s.trial() == kPhaseStop) {
          std::lock_guard<std::mutex> lock(m);
          stop = true;
          cv.notify_all();
        }
      },
      data_sharing_tweak<fdds::DataReaderQos>(o));

  std::printf("pong: domain %u, profile %s, type %s, %s, waiting for ping (idle timeout %.1f s)\n", o.domain,
              o.profile.c_str(), o.type.c_str(), o.keystore.empty() ? "unsecured" : "secured", o.timeout_s);
  std::fflush(stdout);

  const auto idle = std::chrono::duration_cast<clock_type::duration>(std::chrono::duration<double>(o.timeout_s));
  std::unique_lock<std::mutex> lock(m);
  while (!stop) {
    cv.wait_for(lock, std::chrono::milliseconds(100));
    const clock_type::time_point last{clock_type::duration(last_rx_ns.load())};
    if (clock_type::now() - last > idle) {
      std::printf("pong: idle for %.1f s, exiting\n", o.timeout_s);
      break;
    }
  }
  lock.unlock();
  writer.wait_for_acknowledgments(std::chrono::seconds(1));
  std::printf("pong: answered %llu samples\n", static_cast<unsigned long long>(answered.load()));
  return 0;
}

// ------------------------------------------------------------------- ping
template <class PubSubT>
int run_ping(const Options& o) {
  using Sample = typename PubSubT::type;
  auto participant = make_participant(o);

  // State shared with the reception thread.
  std::mutex m;
  std::condition_variable cv;
  std::uint32_t want_phase = 0;
  std::uint32_t want_step = 0;
  bool replied = false;
  clock_type::time_point sent_at;
  clock_type::time_point received_at;
  std::uint64_t stale = 0;  // late replies of already timed-out pings

  auto writer = participant.template create_writer<PubSubT>(ping_topic(o), o.profile + "_writer",
                                                            data_sharing_tweak<fdds::DataWriterQos>(o));
  auto reader = participant.template create_reader<PubSubT>(
      pong_topic(o), o.profile + "_reader",
      [&](const Sample& s, const fdds::SampleInfo&) {
        const auto now = clock_type::now();  // timestamp first
        std::lock_guard<std::mutex> lock(m);
        if (s.trial() == want_phase && s.step() == want_step && !replied) {
          received_at = now;
          replied = true;
          cv.notify_one();
        } else {
          ++stale;
        }
      },
      data_sharing_tweak<fdds::DataReaderQos>(o));

  const auto timeout =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::duration<double>(o.timeout_s));
  mrlc::dds::require_matched({&writer, &reader}, timeout);

  Sample sample;
  sample.robot_id(0);

  // Send (phase, step) and wait up to `wait` for its echo; RTT in us or <0.
  auto exchange = [&](std::uint32_t phase, std::uint32_t step, std::chrono::milliseconds wait) -> double {
    sample.trial(phase);
    sample.step(step);
    {
      std::lock_guard<std::mutex> lock(m);
      want_phase = phase;
      want_step = step;
      replied = false;
      sent_at = clock_type::now();
    }
    // Not under the lock: the reply may arrive before write() returns.
    if (!writer.write(sample)) {
      return -1.0;
    }
    std::unique_lock<std::mutex> lock(m);
    if (!cv.wait_for(lock, wait, [&] { return replied; })) {
      return -1.0;
    }
    return std::chrono::duration<double, std::micro>(received_at - sent_at).count();
  };

  // Matching is not symmetric in time: pong's writer may not yet know our
  // reader. Repeat the first ping until an echo comes back.
  std::uint32_t step = 0;
  const auto first_deadline = clock_type::now() + timeout;
  while (exchange(kPhaseWarmup, step++, std::chrono::milliseconds(50)) < 0) {
    if (clock_type::now() > first_deadline) {
      std::fprintf(stderr, "ping: no echo from pong within %.1f s\n", o.timeout_s);
      return 2;
    }
  }
  for (std::uint32_t i = 0; i < o.warmup; ++i) {
    exchange(kPhaseWarmup, step++, std::chrono::milliseconds(500));
  }

  std::vector<double> rtt_us;
  rtt_us.reserve(o.samples);
  std::uint64_t lost = 0;
  const auto t_start = clock_type::now();
  for (std::uint32_t i = 0; i < o.samples; ++i) {
    const double rtt = exchange(kPhaseMeasure, i, std::chrono::milliseconds(1000));
    if (rtt < 0) {
      ++lost;
    } else {
      rtt_us.push_back(rtt);
    }
    if (o.interval_us > 0) {
      std::this_thread::sleep_for(std::chrono::microseconds(o.interval_us));
    }
  }
  const double elapsed_s = std::chrono::duration<double>(clock_type::now() - t_start).count();

  // Tell pong to stop (a few times in case the profile is best-effort).
  for (int i = 0; i < 3; ++i) {
    sample.trial(kPhaseStop);
    sample.step(static_cast<std::uint32_t>(i));
    (void)writer.write(sample);  // repeated: one of the three is enough
  }
  writer.wait_for_acknowledgments(std::chrono::seconds(1));

  // Paced: the round trips a loop of that period would have missed its deadline on (lost ones too).
  const auto over_interval =
      static_cast<std::uint64_t>(std::count_if(rtt_us.begin(), rtt_us.end(),
                                               [&](double rtt) { return rtt > static_cast<double>(o.interval_us); })) +
      lost;
  const mrlc::bench::RttStats st = mrlc::bench::rtt_stats(rtt_us);
  std::uint64_t stale_count = 0;
  {
    std::lock_guard<std::mutex> lock(m);
    stale_count = stale;
  }
  std::printf(
      "ping: profile %s, type %s (%u B payload), transport %s, data-sharing %s, %s\n"
      "  samples %zu (lost %llu, stale %llu) in %.2f s\n"
      "  RTT us: median %.1f  p90 %.1f  p99 %.1f  p99.9 %.1f  min %.1f  max %.1f  mean %.1f\n",
      o.profile.c_str(), o.type.c_str(), PubSubT().m_typeSize - 4, o.transport.c_str(), o.data_sharing.c_str(),
      o.keystore.empty() ? "unsecured" : "secured (DDS Security)", st.n, static_cast<unsigned long long>(lost),
      static_cast<unsigned long long>(stale_count), elapsed_s, st.p50, st.p90, st.p99, st.p999, st.min, st.max,
      st.mean);
  if (o.interval_us > 0) {
    std::printf("  longer than the %u us interval: %llu of %u (%.3f %%)\n", o.interval_us,
                static_cast<unsigned long long>(over_interval), o.samples,
                100.0 * static_cast<double>(over_interval) / static_cast<double>(o.samples));
  }

  if (!o.json.empty()) {
    mrlc::bench::PingReport report;
    report.profile = o.profile;
    report.type = o.type;
    report.transport = o.transport;
    report.data_sharing = o.data_sharing;
    report.secured = !o.keystore.empty();
    report.rtt = st;
    report.lost = lost;
    report.interval_us = o.interval_us;
    report.over_interval = over_interval;
    std::ofstream f(o.json);
    f << mrlc::bench::report_json(report).dump(2) << '\n';
    if (!f) {
      std::fprintf(stderr, "ping: cannot write %s\n", o.json.c_str());
      return 1;
    }
  }
  return lost == 0 ? 0 : 3;
}

template <class PubSubT>
int run(const Options& o) {
  return o.role == "ping" ? run_ping<PubSubT>(o) : run_pong<PubSubT>(o);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  o.profiles_file = mrlc::dds::default_profiles_file();

  CLI::App app{"Fast DDS ping-pong round-trip benchmark"};
  app.add_option("--role", o.role, "ping (measures) or pong (echoes)")
      ->required()
      ->check(CLI::IsMember({"ping", "pong"}));
  app.add_option("--domain", o.domain, "DDS domain id (keep off the deployment's)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--samples", o.samples, "measured round trips (ping)")->capture_default_str();
  app.add_option("--warmup", o.warmup, "unmeasured round trips first (ping)")->capture_default_str();
  app.add_option("--profile", o.profile, "XML profile base name: uses <NAME>_writer and <NAME>_reader")
      ->capture_default_str();
  app.add_option("--profiles-file", o.profiles_file, "Fast DDS XML profiles file")->capture_default_str();
  app.add_option("--type", o.type, "sample type: ping (12 B) or joint_state (64 B)")
      ->check(CLI::IsMember({"ping", "joint_state"}))
      ->capture_default_str();
  app.add_option("--transport", o.transport, "profile | udp | shm")
      ->check(CLI::IsMember({"profile", "udp", "shm"}))
      ->capture_default_str();
  app.add_option("--data-sharing", o.data_sharing, "profile | auto | on | off")
      ->check(CLI::IsMember({"profile", "auto", "on", "off"}))
      ->capture_default_str();
  app.add_option("--interval-us", o.interval_us, "pause between round trips (ping)")->capture_default_str();
  app.add_option("--timeout", o.timeout_s, "matching timeout / pong idle timeout [s]")->capture_default_str();
  app.add_option("--json", o.json, "also write the statistics to this JSON file (ping)")->capture_default_str();
  app.add_option("--keystore", o.keystore,
                 "DDS Security keystore (deploy/keys): ping as robot0/servo, pong as robot0/plant, "
                 "on mrlc/robot0/servo_command and mrlc/robot0/joint_state")
      ->check(CLI::ExistingDirectory);
  CLI11_PARSE(app, argc, argv);

  try {
    return o.type == "ping" ? run<mrlc_bench::PingPubSubType>(o) : run<mrlc::msg::JointStatePubSubType>(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_pingpong (%s): %s\n", o.role.c_str(), e.what());
    return 1;
  }
}
