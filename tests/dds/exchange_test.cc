// exchange_test.cc (dds_exchange_test) -- two processes exchange MRLC samples
// through the XML profiles.
//
//   dds_exchange_test joint_state  --domain D --profiles F [--transport T]
//       The parent reads mrlc/robot7/joint_state (lockstep_reader); a child
//       process writes one JointState (lockstep_writer). The values must
//       arrive bit-identical. The parent also checks, from discovery, that
//       the remote writer announces a TypeObject and no TypeInformation.
//
//   dds_exchange_test late_joiner  --domain D --profiles F [--steps N] [--transport T]
//       A child publishes FeedforwardProfile for trials 1 and 2, THEN the
//       parent creates its reader (feedforward_reader, transient-local). The
//       parent must receive exactly trial 2 (keep-last 1) with N steps intact.
//       With --transport udp or shm, both processes check that it is the transport
//       they really use (their UDP sockets and shared-memory files, /proc/self).
//
// Child processes are killed and reaped on every exit path of the parent.
// Exit code 0 = pass.
#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include <mrlc/dds/participant.h>
#include <mrlc/dds/topics.h>
#include <mrlc_idl/mrlcPubSubTypes.h>
#include <mrlc_idl/mrlcTypeObject.h>

#include "test_util.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
using namespace std::chrono_literals;
using mrlc::test::ChildProcess;
using mrlc::test::NotifyPipe;

constexpr std::uint32_t kRobot = 7;

struct Args {
  std::string command;
  std::uint32_t domain = 200;
  std::string profiles;
  std::string transport = "profile";
  std::uint32_t steps = 720;
  int notify_fd = -1;
  std::string self;
};

mrlc::dds::Participant make_participant(const Args& a, const std::string& name,
                                        fdds::DomainParticipantListener* listener = nullptr) {
  mrlc::dds::ParticipantOptions o;
  o.domain_id = a.domain;
  o.profiles_file = a.profiles;
  o.name = name;
  o.transport = a.transport == "udp"   ? mrlc::dds::Transport::UdpOnly
                : a.transport == "shm" ? mrlc::dds::Transport::ShmOnly
                                       : mrlc::dds::Transport::Profile;
  o.type_object_registrars = {&registermrlcTypes};
  o.listener = listener;
  return mrlc::dds::Participant(o);
}

std::vector<std::string> child_args(const Args& a, const std::string& command) {
  return {a.self,        command,     "--domain", std::to_string(a.domain), "--profiles", a.profiles,
          "--transport", a.transport, "--steps",  std::to_string(a.steps)};
}

// Values that survive only a bit-exact round trip: -0.0, a subnormal, huge
// and tiny magnitudes, a non-terminating binary fraction.
mrlc::msg::JointState reference_joint_state() {
  mrlc::msg::JointState s;
  s.robot_id(kRobot);
  s.trial(3);
  s.step(719);
  s.position({1.0 / 3.0, -0.0, 4.9406564584124654e-324});
  s.velocity({-1.0e300, 2.5e-300, 6.283185307179586});
  return s;
}

bool same_bits(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

double ff_value(std::uint32_t trial, std::uint32_t step, int joint) {
  return trial * 1000.0 + step + joint * 0.125 + 1.0 / 3.0;
}

mrlc::msg::FeedforwardProfile make_profile(std::uint32_t trial, std::uint32_t steps) {
  mrlc::msg::FeedforwardProfile p;
  p.robot_id(kRobot);
  p.trial(trial);
  p.step(0);
  p.m().resize(3 * std::size_t{steps});
  for (std::uint32_t t = 0; t < steps; ++t) {
    for (int j = 0; j < 3; ++j) {
      p.m()[3 * t + static_cast<std::size_t>(j)] = ff_value(trial, t, j);
    }
  }
  return p;
}

/// Records what discovery says about the remote JointState writer.
class DiscoveryProbe : public fdds::DomainParticipantListener {
 public:
  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) {
      return;
    }
    std::lock_guard<std::mutex> lock(mutex);
    seen = true;
    has_type_object = info.info.has_type();
    has_type_information = info.info.has_type_information() && info.info.type_information().assigned();
    type_name = info.info.typeName().to_string();
  }

  std::mutex mutex;
  bool seen = false;
  bool has_type_object = false;
  bool has_type_information = false;
  std::string type_name;
};

/// --transport udp | shm must be the transport this process really uses while its participant exists
/// (seen in /proc/self, TransportUse): shm maps Fast DDS shared-memory files that exist in /dev/shm and
/// owns no UDP socket; udp owns UDP sockets and maps or opens no shared-memory file. Catches a participant
/// that ignores the setting (the profile's default is UDPv4 + SHM: both would show). profile: not checked.
void check_transport_used(const Args& a, const std::string& who) {
  if (a.transport == "profile") {
    return;
  }
  const mrlc::test::TransportUse use = mrlc::test::TransportUse::of_this_process();
  const std::string seen = who + " (--transport " + a.transport + "): " + use.describe();
  if (a.transport == "shm") {
    MRLC_CHECK(!use.shm_files.empty(), seen);
    for (const auto& f : use.shm_files) {
      const std::string path = f.substr(0, f.find(' '));  // maps may append " (deleted)"
      MRLC_CHECK(std::filesystem::exists(path), seen + ": " + path + " is not in /dev/shm");
    }
    MRLC_CHECK(use.udp_sockets == 0, seen);
  } else {
    MRLC_CHECK(use.udp_sockets > 0, seen);
    MRLC_CHECK(use.shm_files.empty(), seen);
  }
  std::printf("%s\n", seen.c_str());
}

// ------------------------------------------------------------------ children

int child_joint_state_writer(const Args& a) {
  auto p = make_participant(a, "test_writer");
  auto w =
      p.create_writer<mrlc::msg::JointStatePubSubType>(mrlc::dds::topic_name(kRobot, mrlc::dds::topics::kJointState),
                                                       std::string(mrlc::dds::topics::kJointState.writer_profile));
  mrlc::dds::require_matched({&w}, 10s);
  MRLC_CHECK(w.write(reference_joint_state()), "write failed");
  MRLC_CHECK(w.wait_for_acknowledgments(5s), "sample not acknowledged");
  return 0;
}

int child_feedforward_writer(const Args& a) {
  auto p = make_participant(a, "test_learner");
  auto w = p.create_writer<mrlc::msg::FeedforwardProfilePubSubType>(
      mrlc::dds::topic_name(kRobot, mrlc::dds::topics::kFeedforward),
      std::string(mrlc::dds::topics::kFeedforward.writer_profile));
  MRLC_CHECK(w.write(make_profile(1, a.steps)), "write trial 1 failed");
  MRLC_CHECK(w.write(make_profile(2, a.steps)), "write trial 2 failed");
  NotifyPipe::notify(a.notify_fd);  // published before any reader exists
  mrlc::dds::require_matched({&w}, 20s);
  MRLC_CHECK(w.wait_for_acknowledgments(10s), "profile not acknowledged");
  check_transport_used(a, "learner");
  std::this_thread::sleep_for(200ms);
  return 0;
}

// ------------------------------------------------------------------- parents

int parent_joint_state(const Args& a) {
  // Fork before this process starts any Fast DDS thread or socket.
  ChildProcess child(child_args(a, "joint_state_writer"));

  DiscoveryProbe probe;
  auto p = make_participant(a, "test_reader", &probe);

  std::mutex m;
  std::condition_variable cv;
  std::vector<mrlc::msg::JointState> got;
  auto r =
      p.create_reader<mrlc::msg::JointStatePubSubType>(mrlc::dds::topic_name(kRobot, mrlc::dds::topics::kJointState),
                                                       std::string(mrlc::dds::topics::kJointState.reader_profile),
                                                       [&](const mrlc::msg::JointState& s, const fdds::SampleInfo&) {
                                                         std::lock_guard<std::mutex> lock(m);
                                                         got.push_back(s);
                                                         cv.notify_all();
                                                       });

  {
    std::unique_lock<std::mutex> lock(m);
    MRLC_CHECK(cv.wait_for(lock, 15s, [&] { return !got.empty(); }), "no JointState received within 15 s");
  }
  MRLC_CHECK(child.wait(10s) == 0, "writer process failed");

  std::lock_guard<std::mutex> lock(m);
  MRLC_CHECK(got.size() == 1, "expected 1 sample, got " + std::to_string(got.size()));
  const mrlc::msg::JointState ref = reference_joint_state();
  const mrlc::msg::JointState& s = got.front();
  MRLC_CHECK(s.robot_id() == ref.robot_id() && s.trial() == ref.trial() && s.step() == ref.step(), "header differs");
  MRLC_CHECK(same_bits(s.position(), ref.position()), "position differs");
  MRLC_CHECK(same_bits(s.velocity(), ref.velocity()), "velocity differs");

  std::lock_guard<std::mutex> plock(probe.mutex);
  MRLC_CHECK(probe.seen, "remote writer not reported by discovery");
  MRLC_CHECK(probe.type_name == "mrlc::msg::JointState", "type name " + probe.type_name);
  MRLC_CHECK(probe.has_type_object, "remote writer announced no TypeObject");
  MRLC_CHECK(!probe.has_type_information, "remote writer announced TypeInformation");
  std::printf("joint_state: received bit-identical sample; TypeObject yes, TypeInformation no\n");
  return 0;
}

int parent_late_joiner(const Args& a) {
  NotifyPipe ready;
  std::vector<std::string> args = child_args(a, "feedforward_writer");
  args.push_back("--notify-fd");
  args.push_back(std::to_string(ready.write_fd()));
  ChildProcess child(args);
  MRLC_CHECK(ready.wait(20s), "learner process did not publish its profiles");

  // Only now does the reader exist: it is a late joiner.
  auto p = make_participant(a, "test_servo");
  std::mutex m;
  std::condition_variable cv;
  std::vector<mrlc::msg::FeedforwardProfile> got;
  auto r = p.create_reader<mrlc::msg::FeedforwardProfilePubSubType>(
      mrlc::dds::topic_name(kRobot, mrlc::dds::topics::kFeedforward),
      std::string(mrlc::dds::topics::kFeedforward.reader_profile),
      [&](const mrlc::msg::FeedforwardProfile& s, const fdds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(m);
        got.push_back(s);
        cv.notify_all();
      });
  {
    std::unique_lock<std::mutex> lock(m);
    MRLC_CHECK(cv.wait_for(lock, 15s, [&] { return !got.empty(); }),
               "late joiner received no FeedforwardProfile within 15 s");
  }
  // While the participant still exists: the transport of this process is the one asked for.
  check_transport_used(a, "late joiner");
  MRLC_CHECK(child.wait(15s) == 0, "learner process failed");

  std::lock_guard<std::mutex> lock(m);
  MRLC_CHECK(got.size() == 1, "expected only the latest profile, got " + std::to_string(got.size()) + " samples");
  const mrlc::msg::FeedforwardProfile& s = got.front();
  MRLC_CHECK(s.trial() == 2, "got trial " + std::to_string(s.trial()) + ", expected 2");
  MRLC_CHECK(s.m().size() == 3 * std::size_t{a.steps}, "got " + std::to_string(s.m().size() / 3) + " steps");
  const mrlc::msg::FeedforwardProfile ref = make_profile(2, a.steps);
  for (std::size_t t = 0; t < s.m().size(); ++t) {
    MRLC_CHECK(same_bits(s.m()[t], ref.m()[t]), "value " + std::to_string(t) + " differs");
  }
  std::printf("late_joiner: got trial 2 only, %u steps (%zu B payload) intact\n", a.steps,
              static_cast<std::size_t>(mrlc::msg::FeedforwardProfile::getCdrSerializedSize(s)));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // keep order with stderr in ctest logs
  Args a;
  a.self = argv[0];
  a.profiles = mrlc::dds::default_profiles_file();
  CLI::App app{"two-process DDS exchange test"};
  app.add_option("command", a.command, "joint_state | late_joiner (children: *_writer)")
      ->required()
      ->check(CLI::IsMember({"joint_state", "late_joiner", "joint_state_writer", "feedforward_writer"}));
  app.add_option("--domain", a.domain, "private DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--profiles", a.profiles, "Fast DDS XML profiles file");
  app.add_option("--transport", a.transport, "profile | udp | shm")->check(CLI::IsMember({"profile", "udp", "shm"}));
  app.add_option("--steps", a.steps, "feedforward profile length N")->check(CLI::Range(1u, mrlc::msg::MAX_TRIAL_STEPS));
  app.add_option("--notify-fd", a.notify_fd, "internal: pipe to the parent");
  CLI11_PARSE(app, argc, argv);

  mrlc::test::LogCounter::install();
  int rc = 1;
  try {
    if (a.command == "joint_state")
      rc = parent_joint_state(a);
    else if (a.command == "late_joiner")
      rc = parent_late_joiner(a);
    else if (a.command == "joint_state_writer")
      rc = child_joint_state_writer(a);
    else
      rc = child_feedforward_writer(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FAIL (%s): %s\n", a.command.c_str(), e.what());
    rc = 1;
  }
  const int log_issues = mrlc::test::LogCounter::count();
  if (log_issues != 0) {
    std::fprintf(stderr, "FAIL (%s): Fast DDS logged %d error(s)/warning(s)\n", a.command.c_str(), log_issues);
    rc = rc == 0 ? 1 : rc;
  }
  return rc;
}
