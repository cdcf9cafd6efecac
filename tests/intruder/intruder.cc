// mrlc_intruder: a stranger on the domain, as a hostile tester would write one: a Fast DDS program with the
// project's types that forges samples on one of a robot's lockstep topics while a run goes on, and counts
// what it can read of the run.
//
//   mrlc_intruder --domain D [--robot-id R] [--forge TOPIC]... [--duration S] [--period-ms P]
//                 [--announce ROLE] [--keystore DIR --enclave NAME] [--udp]
//
// --forge TOPIC   servo_command, joint_state, plant_trace, force_trace, feedforward, trial_control,
//                 trial_summary or status_learner: one forged sample every P ms (default 2), stamped with the
//                 trial and step the run is at (learned from joint_state while it can read it), so that a
//                 reader that checks only robot, trial and step takes it. The values are what would harm:
//                 commands at 1e3, states and forces at 1e2, a profile of 1e3, START of trial 4000000000.
// --announce ROLE announce itself as the deployment's ROLE, with a run token of its own (peers.h): a
//                 stranger that knows the protocol but not this launch's token; with --token T, this launch's
//                 token (read from the run's launch.yaml): a forged identity, which only DDS Security stops,
//                 and which the value checks of every role still face (--nan: NaN in every forged value;
//                 --value X: X, e.g. a small one that passes them; --trial K: for trial K, to meet the
//                 real samples).
// --keystore DIR --enclave NAME  authenticate with that enclave's identity (e.g. robot0/logger): a valid
//                 participant of another role; a writer its permissions refuse is reported, not fatal.
// Prints, at the end: `forged <topic> <n>` per topic (or `refused <topic>` when the writer could not be
// created) and `received <n>` (samples of the robot's topics it read), after --duration or at SIGINT/SIGTERM.
// Exit status: 0, 2 bad command line, 1 when the participant could not be created.
#include <mrlc_idl/mrlcPubSubTypes.h>
#include <mrlc_idl/mrlcTypeObject.h>
#include <CLI/CLI.hpp>
#include <fastdds/dds/log/Log.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "mrlc/dds/participant.h"
#include "mrlc/dds/peers.h"
#include "mrlc/dds/security.h"
#include "mrlc/dds/topics.h"

namespace {

namespace mdds = mrlc::dds;
namespace msg = mrlc::msg;

std::atomic<std::uint32_t> g_trial{0}, g_step{0};
double g_command = 1e3, g_state = 1e2;     // the forged values (--nan: NaN)
std::atomic<std::uint64_t> g_received{0};  // samples of other participants (not its own forgeries)
eprosima::fastrtps::rtps::GuidPrefix_t g_own_prefix;
volatile std::sig_atomic_t g_stop = 0;  // SIGINT or SIGTERM: stop forging, print the counts

/// One forging writer: a sample maker and the writer.
struct Forger {
  std::string topic;
  std::function<bool()> write_one;
  std::uint64_t written = 0;
  bool refused = false;
};

template <class PubSubT>
std::unique_ptr<Forger> make_forger(mdds::Participant& participant, const std::string& topic, const char* profile,
                                    std::function<void(typename PubSubT::type&)> fill) {
  auto forger = std::make_unique<Forger>();
  forger->topic = topic;
  try {
    auto writer = std::make_shared<mdds::Writer<PubSubT>>(participant.create_writer<PubSubT>(topic, profile));
    auto sample = std::make_shared<typename PubSubT::type>();
    forger->write_one = [writer, sample, fill] {
      fill(*sample);
      return writer->write(*sample);
    };
  } catch (const mdds::DdsError& e) {
    forger->refused = true;
    std::cerr << "mrlc_intruder: writer on " << topic << " refused: " << e.what() << '\n';
  }
  return forger;
}

template <class PubSubT>
mdds::Reader<PubSubT> listen(mdds::Participant& participant, const std::string& topic, const char* profile,
                             std::function<void(const typename PubSubT::type&)> seen = {}) {
  return participant.create_reader<PubSubT>(topic, profile, [seen](const typename PubSubT::type& s, const auto& info) {
    if (info.sample_identity.writer_guid().guidPrefix == g_own_prefix) return;
    ++g_received;
    if (seen) seen(s);
  });
}

}  // namespace

int main(int argc, char** argv) {
  int domain = 0;
  std::uint32_t robot = 0;
  std::vector<std::string> forge;
  double duration_s = 10, period_ms = 2;
  std::string announce, token = "0123456789abcdef0123456789abcdef", keystore, enclave;
  bool nan = false, no_read = false;
  std::optional<double> value;
  std::optional<std::uint32_t> trial;
  bool udp = false;
  CLI::App app{"A stranger on the domain: forges samples on a robot's topics and counts what it reads."};
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--robot-id", robot, "the robot whose topics it attacks");
  app.add_option("--forge", forge, "topic leaf to forge (repeatable)")
      ->check(CLI::IsMember({"servo_command", "joint_state", "plant_trace", "force_trace", "feedforward",
                             "trial_control", "trial_summary", "status_learner"}));
  app.add_option("--duration", duration_s, "seconds to run")->check(CLI::PositiveNumber);
  app.add_option("--period-ms", period_ms, "ms between forged samples of a topic")->check(CLI::PositiveNumber);
  app.add_option("--announce", announce, "announce itself as this role (with a token of its own)");
  app.add_option("--token", token, "the run token it announces (default: one of its own)");
  app.add_flag("--nan", nan, "forge NaN values instead of large ones");
  app.add_option("--value", value,
                 "forge this value instead of large ones (e.g. 1e-3: in range, it passes every value check)");
  app.add_flag("--no-read", no_read, "read nothing (forged samples then carry trial 0, step 0)");
  app.add_option("--trial", trial, "stamp forged samples with this trial (with --no-read; default 0)");
  app.add_option("--keystore", keystore, "authenticate with an enclave of this keystore");
  app.add_option("--enclave", enclave, "the enclave, e.g. robot0/logger or observer");
  app.add_flag("--udp", udp, "UDPv4 only (e.g. to be seen by a capture)");
  CLI11_PARSE(app, argc, argv);
  if (keystore.empty() != enclave.empty()) {
    std::cerr << "mrlc_intruder: --keystore and --enclave go together\n";
    return 2;
  }

  if (nan) g_command = g_state = std::numeric_limits<double>::quiet_NaN();
  if (value) g_command = g_state = *value;
  if (trial) g_trial = *trial;
  std::unique_ptr<mdds::Participant> participant;
  try {
    mdds::ParticipantOptions options;
    options.domain_id = static_cast<std::uint32_t>(domain);
    options.profiles_file = mdds::default_profiles_file();
    options.name = "stranger";
    options.type_object_registrars = {&registermrlcTypes};
    if (udp) options.transport = mdds::Transport::UdpOnly;
    if (!announce.empty()) options.user_data = mdds::peer_user_data({token, announce, robot});
    if (!keystore.empty()) options.security = mdds::keystore_files(keystore, enclave);
    participant = std::make_unique<mdds::Participant>(options);
  } catch (const std::exception& e) {
    std::cerr << "mrlc_intruder: no participant: " << e.what() << '\n';
    std::cout << "participant refused" << std::endl;
    return 1;
  }
  g_own_prefix = participant->native()->guid().guidPrefix;
  auto name = [robot](const char* leaf) { return mdds::topic_name(robot, std::string_view(leaf)); };

  // What it can read of the run (every topic of the robot); joint_state tells where the run is.
  std::vector<std::shared_ptr<void>> readers;
  auto keep = [&readers](auto reader) { readers.push_back(std::make_shared<decltype(reader)>(std::move(reader))); };
  if (!no_read) try {
      keep(listen<msg::JointStatePubSubType>(*participant, name("joint_state"), "lockstep_reader",
                                             [](const msg::JointState& s) {
                                               g_trial = s.trial();
                                               g_step = s.step();
                                             }));
      keep(listen<msg::ServoCommandPubSubType>(*participant, name("servo_command"), "lockstep_reader"));
      keep(listen<msg::PlantStatePubSubType>(*participant, name("plant_state"), "lockstep_reader"));
      keep(listen<msg::PlantTracePubSubType>(*participant, name("plant_trace"), "trace_reader"));
      keep(listen<msg::FeedforwardProfilePubSubType>(*participant, name("feedforward"), "feedforward_reader"));
      keep(listen<msg::TrialSummaryPubSubType>(*participant, name("trial_summary"), "control_reader"));
    } catch (const mdds::DdsError& e) {
      std::cerr << "mrlc_intruder: reader refused: " << e.what() << '\n';
    }

  std::vector<std::unique_ptr<Forger>> forgers;
  for (const std::string& leaf : forge) {
    const std::string topic = name(leaf == "status_learner" ? "status/learner" : leaf.c_str());
    if (leaf == "servo_command")
      forgers.push_back(make_forger<msg::ServoCommandPubSubType>(*participant, topic, "lockstep_writer",
                                                                 [robot](msg::ServoCommand& c) {
                                                                   c.robot_id(robot), c.trial(g_trial), c.step(g_step);
                                                                   c.command({g_command, g_command, g_command});
                                                                   c.feedforward({g_command, g_command, g_command});
                                                                 }));
    else if (leaf == "joint_state")
      forgers.push_back(
          make_forger<msg::JointStatePubSubType>(*participant, topic, "lockstep_writer", [robot](msg::JointState& s) {
            s.robot_id(robot), s.trial(g_trial), s.step(g_step + 1);
            s.position({g_state, g_state, g_state});
            s.velocity({g_state, g_state, g_state});
          }));
    else if (leaf == "plant_trace")
      forgers.push_back(
          make_forger<msg::PlantTracePubSubType>(*participant, topic, "trace_writer", [robot](msg::PlantTrace& t) {
            t.robot_id(robot), t.trial(g_trial), t.step((g_step / msg::TRACE_CHUNK_STEPS) * msg::TRACE_CHUNK_STEPS);
            t.measured().assign(6 * msg::TRACE_CHUNK_STEPS, g_state);
            t.true_state().assign(6 * msg::TRACE_CHUNK_STEPS, g_state);
            t.force_true().assign(3 * msg::TRACE_CHUNK_STEPS, g_state);
            t.command().assign(3 * msg::TRACE_CHUNK_STEPS, g_command);
            t.feedforward().assign(3 * msg::TRACE_CHUNK_STEPS, g_command);
            t.held().assign(msg::TRACE_CHUNK_STEPS, 0);
          }));
    else if (leaf == "force_trace")
      forgers.push_back(
          make_forger<msg::ForceTracePubSubType>(*participant, topic, "trace_writer", [robot](msg::ForceTrace& t) {
            t.robot_id(robot), t.trial(g_trial), t.step((g_step / msg::TRACE_CHUNK_STEPS) * msg::TRACE_CHUNK_STEPS);
            t.force().assign(3 * msg::TRACE_CHUNK_STEPS, g_state);
          }));
    else if (leaf == "feedforward")
      forgers.push_back(make_forger<msg::FeedforwardProfilePubSubType>(
          *participant, topic, "feedforward_writer", [robot](msg::FeedforwardProfile& p) {
            p.robot_id(robot), p.trial(g_trial + 1), p.step(0);
            p.m().assign(3 * 720, g_command);
          }));
    else if (leaf == "trial_control")
      forgers.push_back(make_forger<msg::TrialControlPubSubType>(*participant, topic, "control_writer",
                                                                 [robot](msg::TrialControl& c) {
                                                                   c.robot_id(robot), c.trial(4000000000u), c.step(0);
                                                                   c.command(msg::TRIAL_START);
                                                                   c.num_steps(720);
                                                                 }));
    else if (leaf == "trial_summary")
      forgers.push_back(make_forger<msg::TrialSummaryPubSubType>(*participant, topic, "control_writer",
                                                                 [robot](msg::TrialSummary& s) {
                                                                   s.robot_id(robot), s.trial(g_trial), s.step(720);
                                                                   s.w_inf({g_state, g_state, g_state});
                                                                   s.f_max(g_command);
                                                                 }));
    else if (leaf == "status_learner")
      forgers.push_back(make_forger<msg::ComponentStatusPubSubType>(
          *participant, topic, "status_writer",
          [robot](msg::ComponentStatus& s) { s.robot_id(robot), s.role("learner"), s.state(msg::COMPONENT_READY); }));
  }

  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  const auto period = std::chrono::duration<double, std::milli>(period_ms);
  auto next = std::chrono::steady_clock::now();
  std::signal(SIGINT, [](int) { g_stop = 1; });
  std::signal(SIGTERM, [](int) { g_stop = 1; });
  while (std::chrono::steady_clock::now() < end && g_stop == 0) {
    for (auto& f : forgers)
      if (!f->refused && f->write_one()) ++f->written;
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  // Fast DDS logs from its own thread to the same stdout: flushed first, its lines cannot cut into ours.
  eprosima::fastdds::dds::Log::Flush();
  for (const auto& f : forgers) {
    if (f->refused)
      std::cout << "refused " << f->topic << '\n';
    else
      std::cout << "forged " << f->topic << ' ' << f->written << '\n';
  }
  std::cout << "received " << g_received << std::endl;
  return 0;
}
