// mrlc_intruder: a stranger on the domain, as a hostile tester would write one: a Fast DDS program with the
// project's types that forges samples on one of a robot's lockstep topics while a run goes on, and counts
// what it can read of the run.
//
//   mrlc_intruder --domain D [--robot-id R] [--forge TOPIC]... [--duration S] [--period-ms P]
//                 [--announce ROLE] [--race [--steps N]] [--keystore DIR --enclave NAME] [--udp]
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
// --race          forge in step with the run: read joint_state, servo_command, plant_trace and force_trace
//                 (best effort: a reader the run's writers never wait for) and answer each sample at once with a
//                 forgery of what comes next on the lockstep: the command of that very state's step (before the
//                 servo's), the state after that command (before the plant's), the next trace chunks (before
//                 theirs), shaped for --steps N (default 720). A role that used any of them would change the run.
// --keystore DIR --enclave NAME  authenticate with that enclave's identity (e.g. robot0/logger): a valid
//                 participant of another role; a writer its permissions refuse is reported, not fatal.
// Prints `first sample on <topic>` on stderr when it first reads a topic, and at the end: `forged <topic> <n>` per
// topic (or `refused <topic>` when the writer could not be created) and `received <n>` (samples of the robot's topics
// it read), after --duration or at SIGINT/SIGTERM. Exit status: 0, 2 bad command line, 1 when the participant could not
// be created.
#include <mrlc_idl/mrlcPubSubTypes.h>
#include <mrlc_idl/mrlcTypeObject.h>
#include <CLI/CLI.hpp>
#include <fastdds/dds/log/Log.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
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
  auto first = std::make_shared<std::atomic<bool>>(true);
  return participant.create_reader<PubSubT>(topic, profile,
                                            [seen, topic, first](const typename PubSubT::type& s, const auto& info) {
                                              if (info.sample_identity.writer_guid().guidPrefix == g_own_prefix) return;
                                              ++g_received;
                                              // On stderr at once, for a test that waits until the stranger really
                                              // reads a topic.
                                              if (first->exchange(false))
                                                std::cerr << "first sample on " << topic << std::endl;
                                              if (seen) seen(s);
                                            });
}

/// The rows a trace chunk starting at `first` holds in a trial of `steps` steps: states, commands.
std::pair<std::size_t, std::size_t> chunk_rows(std::uint32_t first, std::uint32_t steps) {
  const std::uint32_t end = first + msg::TRACE_CHUNK_STEPS;
  const std::uint32_t states = std::min(end, steps + 1) - first;
  const std::uint32_t commands = first < steps ? std::min(end, steps) - first : 0;
  return {states, commands};
}

/// --race: forgeries of the next step (or chunk), each written the moment the run's own sample is seen. The
/// reader callbacks only queue the work; one thread writes (a write from inside a callback could be delivered
/// back into this process's own readers, whose lock the callback holds).
struct Racer {
  std::mutex mutex;
  std::condition_variable wake;
  std::deque<std::function<void()>> work;
  bool stopping = false;
  std::thread writer_thread;

  void start() {
    writer_thread = std::thread([this] {
      std::unique_lock<std::mutex> lock(mutex);
      for (;;) {
        wake.wait(lock, [this] { return stopping || !work.empty(); });
        if (work.empty()) return;
        auto next = std::move(work.front());
        work.pop_front();
        lock.unlock();
        next();
        lock.lock();
      }
    });
  }
  void queue(std::function<void()> job) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (stopping || work.size() > 1024) return;  // a flood of its own making is not the point
      work.push_back(std::move(job));
    }
    wake.notify_one();
  }
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      stopping = true;
      work.clear();
    }
    wake.notify_one();
    if (writer_thread.joinable()) writer_thread.join();
  }

  std::uint32_t robot = 0, steps = 720;
  std::unique_ptr<mdds::Writer<msg::ServoCommandPubSubType>> command;
  std::unique_ptr<mdds::Writer<msg::JointStatePubSubType>> state;
  std::unique_ptr<mdds::Writer<msg::PlantTracePubSubType>> plant_trace;
  std::unique_ptr<mdds::Writer<msg::ForceTracePubSubType>> force_trace;
  std::atomic<std::uint64_t> commands{0}, states{0}, plant_chunks{0}, force_chunks{0};

  void after_state(const msg::JointState& s) {
    if (s.step() >= steps) return;
    msg::ServoCommand c;
    c.robot_id(robot), c.trial(s.trial()), c.step(s.step());
    c.command({g_command, -g_command, g_command});
    c.feedforward({g_command, g_command, -g_command});
    if (command->write(c)) ++commands;
  }
  void after_command(const msg::ServoCommand& c) {
    msg::JointState s;
    s.robot_id(robot), s.trial(c.trial()), s.step(c.step() + 1);
    s.position({0.05, 1.0, 1.0});  // inside the workspace: only the peer check stands in its way
    s.velocity({g_state, -g_state, g_state});
    if (state->write(s)) ++states;
  }
  void after_plant_chunk(const msg::PlantTrace& real) {
    const std::uint32_t first = real.step() + msg::TRACE_CHUNK_STEPS;
    if (first > steps) return;
    const auto [rows, commanded] = chunk_rows(first, steps);
    msg::PlantTrace t;
    t.robot_id(robot), t.trial(real.trial()), t.step(first);
    t.measured().assign(6 * rows, 0.05);
    t.true_state().assign(6 * rows, 0.05);
    t.force_true().assign(3 * rows, g_state);
    t.command().assign(3 * commanded, g_command);
    t.feedforward().assign(3 * commanded, g_command);
    t.held().assign(commanded, 0);
    if (plant_trace->write(t)) ++plant_chunks;
  }
  void after_force_chunk(const msg::ForceTrace& real) {
    const std::uint32_t first = real.step() + msg::TRACE_CHUNK_STEPS;
    if (first > steps) return;
    msg::ForceTrace t;
    t.robot_id(robot), t.trial(real.trial()), t.step(first);
    t.force().assign(3 * chunk_rows(first, steps).first, g_state);
    if (force_trace->write(t)) ++force_chunks;
  }
};

void best_effort(mdds::fdds::DataReaderQos& qos) {
  qos.reliability().kind = mdds::fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = mdds::fdds::VOLATILE_DURABILITY_QOS;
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
  bool udp = false, race = false;
  std::uint32_t steps = 720;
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
  std::vector<std::string> read_only;
  app.add_option("--read", read_only, "read only this topic leaf (repeatable; default: every one it knows)")
      ->check(CLI::IsMember(
          {"joint_state", "servo_command", "plant_state", "plant_trace", "feedforward", "trial_summary"}));
  app.add_option("--trial", trial, "stamp forged samples with this trial (with --no-read; default 0)");
  app.add_flag("--race", race, "forge each next command, state and trace chunk the moment the run's own is seen");
  app.add_option("--steps", steps, "the run's steps per trial (--race: the shape of the last trace chunk)")
      ->check(CLI::Range(1u, 8192u));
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
  auto reads = [&read_only](const char* leaf) {
    return read_only.empty() || std::find(read_only.begin(), read_only.end(), leaf) != read_only.end();
  };
  if (!no_read) try {
      if (reads("joint_state"))
        keep(listen<msg::JointStatePubSubType>(*participant, name("joint_state"), "lockstep_reader",
                                               [](const msg::JointState& s) {
                                                 g_trial = s.trial();
                                                 g_step = s.step();
                                               }));
      if (reads("servo_command"))
        keep(listen<msg::ServoCommandPubSubType>(*participant, name("servo_command"), "lockstep_reader"));
      if (reads("plant_state"))
        keep(listen<msg::PlantStatePubSubType>(*participant, name("plant_state"), "lockstep_reader"));
      if (reads("plant_trace"))
        keep(listen<msg::PlantTracePubSubType>(*participant, name("plant_trace"), "trace_reader"));
      if (reads("feedforward"))
        keep(listen<msg::FeedforwardProfilePubSubType>(*participant, name("feedforward"), "feedforward_reader"));
      if (reads("trial_summary"))
        keep(listen<msg::TrialSummaryPubSubType>(*participant, name("trial_summary"), "control_reader"));
    } catch (const mdds::DdsError& e) {
      std::cerr << "mrlc_intruder: reader refused: " << e.what() << '\n';
    }

  Racer racer;
  if (race) try {
      racer.robot = robot;
      racer.steps = steps;
      racer.command = std::make_unique<mdds::Writer<msg::ServoCommandPubSubType>>(
          participant->create_writer<msg::ServoCommandPubSubType>(name("servo_command"), "lockstep_writer"));
      racer.state = std::make_unique<mdds::Writer<msg::JointStatePubSubType>>(
          participant->create_writer<msg::JointStatePubSubType>(name("joint_state"), "lockstep_writer"));
      racer.plant_trace = std::make_unique<mdds::Writer<msg::PlantTracePubSubType>>(
          participant->create_writer<msg::PlantTracePubSubType>(name("plant_trace"), "trace_writer"));
      racer.force_trace = std::make_unique<mdds::Writer<msg::ForceTracePubSubType>>(
          participant->create_writer<msg::ForceTracePubSubType>(name("force_trace"), "trace_writer"));
      // Each sample of the run's own writers queues the racer's answer to it.
      const auto answer = [&](auto pub_sub, const char* leaf, const char* profile, auto after) {
        using PubSubT = decltype(pub_sub);
        keep(participant->create_reader<PubSubT>(
            name(leaf), profile,
            [&racer, after](const typename PubSubT::type& sample, const auto& info) {
              if (info.sample_identity.writer_guid().guidPrefix != g_own_prefix)
                racer.queue([&racer, after, copy = sample] { (racer.*after)(copy); });
            },
            best_effort));
      };
      answer(msg::JointStatePubSubType(), "joint_state", "lockstep_reader", &Racer::after_state);
      answer(msg::ServoCommandPubSubType(), "servo_command", "lockstep_reader", &Racer::after_command);
      answer(msg::PlantTracePubSubType(), "plant_trace", "trace_reader", &Racer::after_plant_chunk);
      answer(msg::ForceTracePubSubType(), "force_trace", "trace_reader", &Racer::after_force_chunk);
      racer.start();
    } catch (const mdds::DdsError& e) {
      std::cerr << "mrlc_intruder: --race: " << e.what() << '\n';
      return 1;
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
  readers.clear();  // no callback queues work after this
  racer.stop();
  // Fast DDS logs from its own thread to the same stdout: flushed first, its lines cannot cut into ours.
  eprosima::fastdds::dds::Log::Flush();
  for (const auto& f : forgers) {
    if (f->refused)
      std::cout << "refused " << f->topic << '\n';
    else
      std::cout << "forged " << f->topic << ' ' << f->written << '\n';
  }
  if (race)
    std::cout << "raced servo_command " << racer.commands << "\nraced joint_state " << racer.states
              << "\nraced plant_trace " << racer.plant_chunks << "\nraced force_trace " << racer.force_chunks << '\n';
  std::cout << "received " << g_received << std::endl;
  return 0;
}
