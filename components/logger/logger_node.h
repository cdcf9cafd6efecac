// mrlc_logger: records the run of one robot into its run directory, the same files as the in-process runner.
//
// Topics of robot r (all read, none written; QoS profiles in config/dds_profiles.xml):
//   reads   mrlc/robot<r>/plant_trace    PlantTrace          trace        x_hat_k(j), x_k(j), f_k(j), j = 0..N,
//                                                                         u_k(j), m_k(j) applied, j < N <- plant
//           mrlc/robot<r>/force_trace    ForceTrace          trace        f_hat_k(j)                <- force_sensor
//           mrlc/robot<r>/feedforward    FeedforwardProfile  feedforward  m_k as published          <- learner
//           mrlc/robot<r>/trial_summary  TrialSummary        control      figures of trial k        <- learner
//           mrlc/robot<r>/trial_control  TrialControl        control      START(k), END(k), ABORT   <- learner
// Run directory:
//   config.yaml    the effective configuration
//   metadata.yaml  version, seed, robot, domain, configuration sources, start time, executable; rewritten at
//                  the end with the end time, the trials written, the samples received and rejected per
//                  topic, and the trials that could not be recorded
//   summary.csv    one row per trial, from the learner's TrialSummary, plus deadline_misses
//   steps.csv      one row per trial and step (mrlc::StepsWriter), w_hat computed here by the same core
//                  function as the in-process runner: same configuration and seed, same bytes
// The per-step topics (joint_state, plant_state, force, servo_command) carry the same values as the traces,
// one step at a time, for the closed loop and for tools; the traces bring them here in chunks of 128 steps,
// which costs the machine far less than seven more deliveries a step (README, "Why trace topics").
// The samples of a trial come from several writers and are not ordered with respect to each other: trial k
// is assembled from its first sample on, whatever the topic. The DDS callbacks only check a sample and copy
// it into its trial's assembler; the main thread writes the trials, in order, once a trial's record is
// complete and its summary has arrived. A trial that can no longer complete (the summary of a later trial
// arrived, or it stayed incomplete for a while after its own summary or its ABORT) is reported and left out,
// never written in part. The run is recorded when the last trial is: exit 0 (1 if a trial was left out).
// Its heartbeat's trial counts the trials written or given up; the learner paces the trials by it.
//
// The role's DDS node (the assembly, give-up policy and files are not a kernel of their own yet); main.cc
// runs it (dds::run_role).
#pragma once

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "mrlc/component.h"
#include "mrlc/dds/convert.h"
#include "mrlc/dds/node.h"
#include "mrlc/sample_checks.h"
#include "mrlc/dds/trace.h"
#include "mrlc/disturbance.h"
#include "mrlc/experiment.h"
#include "mrlc/reference_trajectory.h"
#include "mrlc/run_files.h"
#include "mrlc/table.h"
#include "mrlc/trial_assembly.h"

namespace mrlc::logger {  // its own: names such as Stream or Topic are the logger's

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using Stream = TrialAssembler::Stream;

/// The launcher prints stdout lines with this prefix bare, as the run's table.
constexpr std::string_view kTableMarker = "|table| ";
/// Trials assembled at the same time (normally two at most: the one being closed and the next).
constexpr std::size_t kSlots = 4;
/// How long a trial may stay incomplete after its summary (or its ABORT) before it is given up.
constexpr auto kIncompleteGrace = std::chrono::seconds(5);
/// After the last trial, how long the logger waits for the learner to confirm it has heard so.
constexpr auto kLearnerConfirm = std::chrono::seconds(5);
/// At a stop, how long a trial with its summary may still take to complete (the launcher's stop timeout
/// before SIGKILL is 2 s by default).
constexpr auto kDrainAtStop = std::chrono::milliseconds(800);
/// Rejected samples logged per topic: the first ones, then one in kRejectLogEvery.
constexpr std::uint64_t kRejectLogFirst = 10;
constexpr std::uint64_t kRejectLogEvery = 1000;

constexpr std::array<Stream, 4> kStreams = {Stream::kJointState, Stream::kForce, Stream::kPlantState,
                                            Stream::kCommand};

const char* stream_name(Stream stream) {
  switch (stream) {
    case Stream::kJointState: return "joint_state";
    case Stream::kForce: return "force";
    case Stream::kPlantState: return "plant_state";
    case Stream::kCommand: return "servo_command";
  }
  return "?";
}

/// The topics read, for the counters.
enum Topic : std::size_t {
  kTopicPlantTrace,
  kTopicForceTrace,
  kTopicFeedforward,
  kTopicSummary,
  kTopicControl,
  kTopics
};
constexpr std::array<const char*, kTopics> kTopicNames = {"plant_trace", "force_trace", "feedforward",
                                                          "trial_summary", "trial_control"};

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%S", &utc);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  char stamp[48];
  std::snprintf(stamp, sizeof stamp, "%s.%03dZ", date, static_cast<int>(ms));
  return stamp;
}

/// A YAML double-quoted scalar.
std::string yaml_quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char escaped[8];
          std::snprintf(escaped, sizeof escaped, "\\x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += escaped;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string executable_path(const char* argv0) {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (!error) return self.string();
  const fs::path absolute = fs::absolute(argv0, error);
  return error ? std::string(argv0) : absolute.lexically_normal().string();
}

struct TopicCounts {
  std::uint64_t received = 0;
  std::uint64_t rejected = 0;
};

struct IncompleteTrial {
  int trial = 0;
  std::string reason;
};

/// What the run recorded; filled by the Recorder (under its mutex), read for metadata.yaml.
struct Report {
  std::string status = "running";  ///< completed, stopped, failed, ...
  std::array<TopicCounts, kTopics> counts{};
  int trials_written = 0;
  std::vector<IncompleteTrial> incomplete;
  std::uint64_t feedforward_mismatches = 0;  ///< steps where the servo's m_k(j) differs from the published m_k
  std::uint64_t intruder_samples = 0;  ///< this logger's samples from writers not of this run (dds/peers.h)
  std::map<std::string, std::uint64_t> rejected_by_role;  ///< the other roles' heartbeats: samples rejected
};

/// metadata.yaml: written at the start, rewritten at the end.
class Metadata {
 public:
  Metadata(fs::path path, const component::Options& options, const LoadedConfig& loaded, std::string executable)
      : path_(std::move(path)),
        options_(options),
        sources_(loaded.sources),
        seed_(loaded.config.experiment.seed),
        trials_(loaded.config.experiment.trials),
        steps_(loaded.config.task.steps),
        executable_(std::move(executable)),
        start_(utc_now()) {}

  void write_start() const { write_text_file(path_, common()); }

  void write_end(const Report& report) const {
    std::string text = common();
    text += "end_time_utc: " + yaml_quoted(utc_now()) + "\n";
    text += "status: " + yaml_quoted(report.status) + "\n";
    text += "trials_written: " + std::to_string(report.trials_written) + "\n";
    text += "samples:\n";
    for (std::size_t t = 0; t < kTopics; ++t)
      text += std::string("  ") + kTopicNames[t] + ": {received: " + std::to_string(report.counts[t].received) +
              ", rejected: " + std::to_string(report.counts[t].rejected) + "}\n";
    text += "feedforward_mismatches: " + std::to_string(report.feedforward_mismatches) + "\n";
    text += "intruder_samples: " + std::to_string(report.intruder_samples) +
            "  # samples of writers that are not this run's own, rejected by the logger\n";
    text += "rejected_by_role:  # every sample a role rejected (intruders' included), as of its last heartbeat\n";
    for (const auto& [role, count] : report.rejected_by_role)
      text += "  " + role + ": " + std::to_string(count) + "\n";
    if (report.incomplete.empty()) {
      text += "incomplete_trials: []\n";
    } else {
      text += "incomplete_trials:\n";
      for (const auto& trial : report.incomplete)
        text += "  - {trial: " + std::to_string(trial.trial) + ", reason: " + yaml_quoted(trial.reason) + "}\n";
    }
    write_text_file(path_, text);
  }

 private:
  std::string common() const {
    std::string text = "# mrlc_logger: how this run was recorded\n";
    text += "version: " + yaml_quoted(MRLC_VERSION) + "\n";
    text += "role: " + yaml_quoted(options_.role) + "\n";
    text += "seed: " + std::to_string(seed_) + "\n";
    text += "robot_id: " + std::to_string(options_.robot_id) + "\n";
    text += "domain: " + std::to_string(options_.domain) + "\n";
    text += "trials: " + std::to_string(trials_) + "\n";
    text += "steps_per_trial: " + std::to_string(steps_) + "\n";
    text += "config_sources:\n";
    for (const auto& source : sources_) text += "  - " + yaml_quoted(source) + "\n";
    text += "start_time_utc: " + yaml_quoted(start_) + "\n";
    text += "executable: " + yaml_quoted(executable_) + "\n";
    return text;
  }

  fs::path path_;
  component::Options options_;
  std::vector<std::string> sources_;
  std::uint64_t seed_;
  int trials_;
  int steps_;
  std::string executable_;
  std::string start_;
};

/// The run directory's CSV files and the live table.
class RunFiles {
 public:
  /// append: continue the files of a resumed run.
  RunFiles(const fs::path& dir, bool append) : files_(dir, {"deadline_misses"}, /*steps=*/true, append) {}

  /// The trial's steps.csv rows, then its summary row, on disk; throws (files cut back) on a write error.
  void write(const TrialRecord& record, const msg::TrialSummary& sample) {
    const TrialSummary summary = dds::to_summary(sample);
    files_.write(record, summary, {static_cast<double>(sample.deadline_misses())});
    if (!header_printed_) {
      const std::string header = format_table_header();
      const auto newline = header.find('\n');
      std::printf("%.*s%s\n", static_cast<int>(kTableMarker.size()), kTableMarker.data(),
                  header.substr(0, newline).c_str());
      if (newline != std::string::npos)
        std::printf("%.*s%s\n", static_cast<int>(kTableMarker.size()), kTableMarker.data(),
                    header.substr(newline + 1).c_str());
      header_printed_ = true;
    }
    std::printf("%.*s%s\n", static_cast<int>(kTableMarker.size()), kTableMarker.data(),
                format_table_row(summary).c_str());
    std::fflush(stdout);
  }

 private:
  TrialFiles files_;
  bool header_printed_ = false;
};

/// One trial being assembled. Slots and their buffers are reused from trial to trial.
struct Slot {
  int trial = -1;        ///< -1: free
  bool writing = false;  ///< handed to the main thread: callbacks leave it alone
  std::unique_ptr<TrialAssembler> assembler;
  bool started = false;
  bool has_summary = false;
  msg::TrialSummary summary;
  bool has_profile = false;
  FeedforwardProfile profile;  ///< m_k as the learner published it
  std::vector<char> held;      ///< per command step: the plant held the last command (realtime, late)
  bool aborted = false;
  std::string abort_reason;
  Clock::time_point closing_since;  ///< when the summary or the ABORT arrived
};

class Recorder {
 public:
  /// first_trial: where a resumed run continues (0 for a new run).
  Recorder(const Config& config, dds::Node& node, RunFiles& files, Report& report, int first_trial)
      : config_(config),
        steps_(config.task.steps),
        trials_(config.experiment.trials),
        experiment_(config),
        node_(node),
        files_(files),
        report_(report),
        no_feedforward_(static_cast<std::size_t>(config.task.steps), Vec3::Zero()),
        plant_trace_reader_(node.reader<msg::PlantTracePubSubType>(
            dds::topics::kPlantTrace,
            [this](const msg::PlantTrace& chunk, const auto&) {
              on_chunk(kTopicPlantTrace, chunk, [&](Slot& slot) {
                const auto verdict = dds::add_chunk(chunk, *slot.assembler, /*with_commands=*/true);
                if (verdict == TrialAssembler::Verdict::kAccepted)
                  std::copy(chunk.held().begin(), chunk.held().end(), slot.held.begin() + chunk.step());
                return verdict;
              });
            })),
        force_trace_reader_(node.reader<msg::ForceTracePubSubType>(
            dds::topics::kForceTrace,
            [this](const msg::ForceTrace& chunk, const auto&) {
              on_chunk(kTopicForceTrace, chunk, [&](Slot& slot) { return dds::add_chunk(chunk, *slot.assembler); });
            })),
        feedforward_reader_(node.reader<msg::FeedforwardProfilePubSubType>(
            dds::topics::kFeedforward, [this](const msg::FeedforwardProfile& p, const auto&) { on_profile(p); })),
        summary_reader_(node.reader<msg::TrialSummaryPubSubType>(
            dds::topics::kTrialSummary, [this](const msg::TrialSummary& s, const auto&) { on_summary(s); })),
        control_reader_(node.reader<msg::TrialControlPubSubType>(
            dds::topics::kTrialControl, [this](const msg::TrialControl& c, const auto&) { on_control(c); })) {
    for (const char* role : {"plant", "servo", "force_sensor", "learner"}) {
      status_readers_.push_back(node.status_reader(role, [this, role](const msg::ComponentStatus& st, const auto&) {
        std::lock_guard<std::mutex> lock(mutex_);
        report_.rejected_by_role[role] = st.samples_rejected();
        if (std::string_view(role) == "learner" && st.state() == msg::COMPONENT_STOPPING &&
            static_cast<int>(st.trial()) >= trials_) {
          learner_done_ = true;
          wake_.notify_all();
        }
      }));
    }
    next_ = first_trial;  // no sample arrives yet: the learner starts only once this logger reports READY
    const ReferenceTrajectory trajectory(config.task);
    desired_.reserve(static_cast<std::size_t>(steps_) + 1);
    for (int j = 0; j <= steps_; ++j) desired_.push_back(trajectory.at_step(j).state());
    for (Slot& slot : slots_) {
      slot.profile.resize(static_cast<std::size_t>(steps_));
      slot.held.assign(static_cast<std::size_t>(steps_), 0);
      slot.abort_reason.reserve(80);
    }
  }

  /// Waits for the peers, then records until the last trial is written or a stop is requested.
  /// Returns the exit status.
  int run() {
    node_.counters().trial = static_cast<std::uint32_t>(next_);  // in the READY heartbeat: where it resumes
    // Each topic has exactly one writer.
    if (!node_.wait_for_peers({{&plant_trace_reader_, 1},
                               {&force_trace_reader_, 1},
                               {&feedforward_reader_, 1},
                               {&summary_reader_, 1},
                               {&control_reader_, 1}})) {
      spdlog::info("stopped before every peer matched; nothing recorded");
      report_.status = "stopped before every peer matched";
      return 0;
    }
    const auto start = Clock::now();
    std::unique_lock<std::mutex> lock(mutex_);
    last_received_at_ = start;  // the silence before trial 0 (discovery) does not count
    component::PauseDetector pause;
    while (next_ < trials_ && !component::stop_requested()) {
      if (Slot* slot = ready(next_)) {
        write(*slot, lock);
        pause.reset();  // writing is not a pause
        continue;
      }
      if (!integrity_error_.empty())
        throw std::runtime_error("integrity error: " + integrity_error_ +
                                 " (two writers of one topic): stopping; the trials recorded before are whole");
      if (const auto gap = pause.poll(); gap > Clock::duration::zero()) leave_out(gap);
      if (give_up_if_hopeless(Clock::now())) continue;
      wake_.wait_for(lock, std::chrono::milliseconds(100));
    }
    if (next_ < trials_) {
      spdlog::info("stopping at trial {} of {}: writing the complete trials still pending", next_, trials_);
      write_pending_at_stop(lock);
    } else {
      // The learner commits its last state once it hears that the last trial is recorded (heartbeats are
      // best effort, repeated every 250 ms): stay until it says so, or a few seconds.
      const auto until = Clock::now() + kLearnerConfirm;
      while (!learner_done_ && !component::stop_requested() && Clock::now() < until)
        wake_.wait_for(lock, std::chrono::milliseconds(50));
      if (!learner_done_ && !component::stop_requested())
        spdlog::warn("the learner did not confirm the end of the run within {} s",
                     std::chrono::duration_cast<std::chrono::seconds>(kLearnerConfirm).count());
    }
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    report_.intruder_samples = node_.intruder_samples();
    log_summary(wall);
    if (next_ < trials_) {  // interrupted: whatever was complete is written
      report_.status = "stopped at trial " + std::to_string(next_);
      return 0;
    }
    if (!report_.incomplete.empty()) {
      report_.status = "completed with " + std::to_string(report_.incomplete.size()) + " trial(s) not recorded";
      return 1;
    }
    report_.status = "completed";
    return 0;
  }

 private:
  // ---- DDS callbacks (Fast DDS threads): check, copy into the trial's assembler, wake the main thread.

  template <class Chunk, class Add>
  void on_chunk(Topic topic, const Chunk& chunk, Add&& add) {
    std::lock_guard<std::mutex> lock(mutex_);
    count_received(topic);
    if (const char* why = dds::chunk_error(chunk, node_.robot_id(), steps_, checks_)) return reject(topic, chunk, why);
    Slot* slot = slot_for(topic, chunk);
    if (slot == nullptr) return;
    const TrialAssembler::Verdict verdict = add(*slot);
    if (verdict == TrialAssembler::Verdict::kConflict) note_conflict(topic, chunk);
    if (verdict != TrialAssembler::Verdict::kAccepted) return reject(topic, chunk, describe(verdict));
    note_progress();
    node_.counters().step = chunk.step();
    if (slot->assembler->complete()) wake_.notify_one();
  }

  void on_profile(const msg::FeedforwardProfile& profile) {
    std::lock_guard<std::mutex> lock(mutex_);
    count_received(kTopicFeedforward);
    if (profile.robot_id() != node_.robot_id()) return reject(kTopicFeedforward, profile, "profile of another robot");
    if (dds::profile_steps(profile) != steps_)
      return reject(kTopicFeedforward, profile, "profile of the wrong length");
    Slot* slot = slot_for(kTopicFeedforward, profile);
    if (slot == nullptr) return;
    if (slot->has_profile) return reject(kTopicFeedforward, profile, "second profile for the trial");
    dds::to_profile(profile, slot->profile);
    if (const char* why = checks_.profile(slot->profile)) return reject(kTopicFeedforward, profile, why);
    slot->has_profile = true;
    note_progress();
  }

  void on_summary(const msg::TrialSummary& summary) {
    std::lock_guard<std::mutex> lock(mutex_);
    count_received(kTopicSummary);
    if (summary.robot_id() != node_.robot_id()) return reject(kTopicSummary, summary, "summary of another robot");
    if (const char* why = checks_.summary(dds::to_summary(summary))) return reject(kTopicSummary, summary, why);
    // Noted even when the summary finds no slot (too many trials in flight): the trials before it must
    // still be given up in time, or the logger would wait for them forever.
    const int k = static_cast<int>(summary.trial());
    if (k > latest_summary_ && k < trials_) {
      latest_summary_ = k;
      latest_summary_at_ = Clock::now();
    }
    Slot* slot = slot_for(kTopicSummary, summary);
    if (slot == nullptr) return;
    if (slot->has_summary) {
      const bool same = slot->summary == summary;
      if (!same) note_conflict(kTopicSummary, summary);
      return reject(kTopicSummary, summary, same ? "duplicate summary" : "conflicting summary");
    }
    slot->summary = summary;
    slot->has_summary = true;
    note_progress();
    if (!slot->aborted) slot->closing_since = Clock::now();
    wake_.notify_one();
  }

  void on_control(const msg::TrialControl& control) {
    std::lock_guard<std::mutex> lock(mutex_);
    count_received(kTopicControl);
    if (control.robot_id() != node_.robot_id()) return reject(kTopicControl, control, "control of another robot");
    const int k = static_cast<int>(control.trial());
    switch (control.command()) {
      case msg::TRIAL_START: {
        if (static_cast<int>(control.num_steps()) != steps_) {
          spdlog::error("START({}) announces {} steps, the configuration has {}: is every role on the same "
                        "configuration?", k, control.num_steps(), steps_);
          return reject(kTopicControl, control, "START with another number of steps");
        }
        Slot* slot = slot_for(kTopicControl, control);
        if (slot == nullptr) return;
        if (slot->started) {  // the learner runs trial k again (it was restarted): start the record over
          spdlog::warn("trial {} started again: its record starts over", k);
          reset(*slot, k);
        }
        slot->started = true;
        note_progress();
        spdlog::debug("trial {} started", k);
        return;
      }
      case msg::TRIAL_END:
        spdlog::debug("trial {} ended", k);
        return;
      case msg::TRIAL_ABORT: {
        spdlog::error("trial {} aborted by the learner at step {}: {}", k, control.step(), control.reason().c_str());
        if (k < next_) return;  // already written or given up
        Slot* slot = slot_for(kTopicControl, control);
        if (slot == nullptr) return;
        slot->aborted = true;
        slot->abort_reason = control.reason().c_str();
        slot->closing_since = Clock::now();
        wake_.notify_one();
        return;
      }
    }
    reject(kTopicControl, control, "unknown trial command");
  }

  void count_received(Topic topic) {
    ++report_.counts[topic].received;
    node_.counters().received++;
  }
  /// A sample was used: the give-up timer counts from here (rejected samples are no progress).
  void note_progress() { last_received_at_ = Clock::now(); }

  /// The slot of the sample's trial, taken from the free ones at the trial's first sample; nullptr (and the
  /// sample rejected) for a trial already closed, beyond the run, or when every slot is busy.
  template <class Sample>
  Slot* slot_for(Topic topic, const Sample& sample) {
    const int k = static_cast<int>(sample.trial());
    const char* refused = k < next_ ? "trial already written or given up"
                          : k >= trials_ ? "trial beyond the configured trials"
                                         : nullptr;
    if (refused != nullptr) {
      reject(topic, sample, refused);
      return nullptr;
    }
    Slot* free_slot = nullptr;
    for (Slot& slot : slots_) {
      if (slot.trial == k) return &slot;
      if (slot.trial < 0 && !slot.writing && free_slot == nullptr) free_slot = &slot;
    }
    if (free_slot == nullptr) {
      reject(topic, sample, "too many trials in flight");
      return nullptr;
    }
    if (!free_slot->assembler)
      free_slot->assembler = std::make_unique<TrialAssembler>(
          steps_, std::vector<Stream>(kStreams.begin(), kStreams.end()));
    reset(*free_slot, k);
    return free_slot;
  }

  void reset(Slot& slot, int k) {
    slot.trial = k;
    slot.writing = false;
    slot.assembler->begin(k, desired_, no_feedforward_);
    slot.started = slot.has_summary = slot.has_profile = slot.aborted = false;
    std::fill(slot.held.begin(), slot.held.end(), 0);
    slot.abort_reason.clear();
  }

  template <class Sample>
  void reject(Topic topic, const Sample& sample, const char* why) {
    ++report_.counts[topic].rejected;
    if (const std::uint64_t n = node_.count_rejected(why); component::worth_logging(n))
      spdlog::warn("{} sample rejected (robot {}, trial {}, step {}): {} [{} so far for this reason]",
                   kTopicNames[topic], sample.robot_id(), sample.trial(), sample.step(), why, n);
  }

  // ---- Main thread, mutex held unless said otherwise.

  Slot* find(int k) {
    for (Slot& slot : slots_)
      if (slot.trial == k && !slot.writing) return &slot;
    return nullptr;
  }

  Slot* ready(int k) {
    Slot* slot = find(k);
    return slot != nullptr && slot->has_summary && slot->assembler->complete() ? slot : nullptr;
  }

  /// What trial k still lacks, e.g. "force 3 of 721, servo_command 720 of 720, the summary".
  std::string missing(int k) {
    const Slot* slot = find(k);
    if (slot == nullptr) return "every sample and the summary";
    std::string text;
    for (const Stream stream : kStreams) {
      const int n = slot->assembler->missing(stream);
      if (n == 0) continue;
      const int total = stream == Stream::kCommand ? steps_ : steps_ + 1;
      text += (text.empty() ? "" : ", ") + std::string(stream_name(stream)) + " " + std::to_string(n) + " of " +
              std::to_string(total);
    }
    if (!slot->has_summary) text += (text.empty() ? "" : ", ") + std::string("the summary");
    return text.empty() ? "nothing" : text;
  }

  /// Gives trial next_ up when it cannot complete any more: it stayed incomplete for the grace period after
  /// its summary or its ABORT, it got neither within the grace period after a later trial's summary, or
  /// nothing at all has arrived for kNothingReceived. True if it was given up.
  bool give_up_if_hopeless(Clock::time_point now) {
    const int k = next_;
    const Slot* slot = find(k);
    const auto grace_s = std::chrono::duration_cast<std::chrono::seconds>(kIncompleteGrace).count();
    std::string why;
    // Samples of trial k may still be on their way when later summaries arrive: topics are not ordered
    // with each other, and under load the per-step topics lag behind the control topic.
    if (slot != nullptr && (slot->has_summary || slot->aborted)) {
      if (now - slot->closing_since <= kIncompleteGrace) return false;
      why = "still incomplete " + std::to_string(grace_s) + " s after its " + (slot->aborted ? "ABORT" : "summary");
    } else if (latest_summary_ > k && now - latest_summary_at_ > kIncompleteGrace) {
      why = "no summary " + std::to_string(grace_s) + " s after that of trial " + std::to_string(latest_summary_);
    } else if (now - last_received_at_ > nothing_received_) {
      // E.g. its summary was lost and the learner has finished: nothing more will come.
      why = "nothing received on any topic for " +
            std::to_string(std::chrono::duration_cast<std::chrono::seconds>(nothing_received_).count()) + " s";
    } else {
      return false;
    }
    give_up(k, why);
    return true;
  }

  /// A second, different sample for what was already received: two writers of one topic. The run stops
  /// (run() throws); nothing of it is used.
  template <class Sample>
  void note_conflict(Topic topic, const Sample& sample) {
    if (!integrity_error_.empty()) return;
    integrity_error_ = std::string(kTopicNames[topic]) + ": trial " + std::to_string(sample.trial()) + " step " +
                       std::to_string(sample.step()) + " differs from the sample already received";
    wake_.notify_all();
  }

  /// This process did not run for `gap`: its silence timers leave that time out.
  void leave_out(Clock::duration gap) {
    for (Slot& slot : slots_) slot.closing_since += gap;
    latest_summary_at_ += gap;
    last_received_at_ += gap;
  }

  /// The heartbeat's trial is the number of trials written or given up: the learner starts trial k only
  /// once it is k, so that this logger never falls the 9 trials behind that the trace writers'
  /// KEEP_LAST 64 history would cost it chunks. Published at once, not at the next period.
  void report_progress() {
    node_.set_state(msg::COMPONENT_RUNNING);
    node_.counters().trial = static_cast<std::uint32_t>(next_);
    node_.beat();
  }

  void give_up(int k, const std::string& why) {
    Slot* slot = find(k);
    std::string reason = why + "; missing " + missing(k);
    if (slot != nullptr && slot->aborted) reason += "; aborted by the learner: " + slot->abort_reason;
    spdlog::error("trial {} not recorded: {}", k, reason);
    report_.incomplete.push_back({k, reason});
    if (slot != nullptr) slot->trial = -1;
    if (next_ == k) next_ = k + 1;
    report_progress();
  }

  /// Writes trial next_, whose record is complete and whose summary is in. The files are written with the
  /// mutex released; the slot is marked so that the callbacks leave it alone meanwhile.
  void write(Slot& slot, std::unique_lock<std::mutex>& lock) {
    const int k = next_;
    slot.writing = true;
    next_ = k + 1;  // from now on samples of trial k are rejected
    const msg::TrialSummary summary = slot.summary;
    lock.unlock();

    TrialRecord& record = slot.assembler->record();
    record.surface_height = draw_trial_conditions(config_, desired_.front(), k).surface_height;
    experiment_.compute_impedance_error(record);
    // The m that came with each applied command must be the learner's m_k (a held command's is the step
    // before's). steps.csv gets m_k itself, beside the u that was applied.
    std::uint64_t mismatches = 0;
    if (slot.has_profile)
      for (std::size_t j = 0; j < record.feedforward.size(); ++j) {
        if (!slot.held[j] && record.feedforward[j] != slot.profile[j]) ++mismatches;
        record.feedforward[j] = slot.profile[j];
      }
    if (mismatches > 0)
      spdlog::error("trial {}: the servo's feedforward differs from the learner's m_{} at {} of {} steps", k, k,
                    mismatches, steps_);
    if (summary.trial() != static_cast<std::uint32_t>(record.trial))
      throw std::logic_error("summary and record of different trials");
    files_.write(record, summary);

    lock.lock();
    report_.feedforward_mismatches += mismatches;
    ++report_.trials_written;
    slot.writing = false;
    slot.trial = -1;
    report_progress();
    spdlog::debug("trial {} written", k);
  }

  /// On a stop: writes, in order, every trial that is complete; a trial in the way is given up, and the
  /// trials left in flight are reported.
  void write_pending_at_stop(std::unique_lock<std::mutex>& lock) {
    // A trial whose summary is in was complete at the learner: its last samples are still on their way
    // (this reader lags behind the others). Give them a moment, well within the launcher's stop timeout.
    const auto drain_until = Clock::now() + kDrainAtStop;
    while (next_ < trials_) {
      if (Slot* slot = ready(next_)) {
        write(*slot, lock);
        continue;
      }
      if (const Slot* slot = find(next_); slot != nullptr && slot->has_summary && Clock::now() < drain_until) {
        wake_.wait_until(lock, drain_until);
        continue;
      }
      bool later_ready = false;
      for (const Slot& slot : slots_)
        if (slot.trial > next_ && !slot.writing && slot.has_summary && slot.assembler->complete()) later_ready = true;
      if (!later_ready) break;
      give_up(next_, "incomplete when the logger stopped, with a later trial complete");
    }
    std::vector<int> in_flight;
    for (const Slot& slot : slots_)
      if (slot.trial >= next_) in_flight.push_back(slot.trial);
    std::sort(in_flight.begin(), in_flight.end());
    for (const int k : in_flight) {
      const std::string reason = "in flight when the logger stopped; missing " + missing(k);
      spdlog::warn("trial {} not recorded: {}", k, reason);
      report_.incomplete.push_back({k, reason});
    }
  }

  void log_summary(double wall_s) {
    std::string counts;
    for (std::size_t t = 0; t < kTopics; ++t)
      counts += (counts.empty() ? "" : ", ") + std::string(kTopicNames[t]) + " " +
                std::to_string(report_.counts[t].received) + "/" + std::to_string(report_.counts[t].rejected);
    spdlog::info("{} of {} trials written in {:.2f} s, {} not recorded; samples received/rejected: {}",
                 report_.trials_written, trials_, wall_s, report_.incomplete.size(), counts);
  }

  const Config config_;
  const SampleChecks checks_{config_.plant};
  const int steps_;
  const int trials_;
  const Experiment experiment_;
  dds::Node& node_;
  RunFiles& files_;
  Report& report_;
  std::vector<Vec6> desired_;
  const FeedforwardProfile no_feedforward_;  ///< begin()'s placeholder: the commands carry the m_k(j) used

  /// Silence on every topic after which the trial being waited for is given up (the learner's stall timeout
  /// is the same): beyond the pause tolerance.
  const Clock::duration nothing_received_ = component::silence_limit(node_.options());
  std::mutex mutex_;
  std::condition_variable wake_;
  std::array<Slot, kSlots> slots_;
  int next_ = 0;            ///< the next trial to write; earlier ones are closed
  std::string integrity_error_;  ///< a conflicting duplicate: the run stops
  bool learner_done_ = false;  ///< the learner heard that every trial is recorded (its STOPPING heartbeat)
  int latest_summary_ = -1;  ///< the latest trial whose summary arrived
  Clock::time_point latest_summary_at_{};  ///< when it arrived
  Clock::time_point last_received_at_ = Clock::now();  ///< the latest sample used, of any topic

  // Last: destroyed first, so that no callback runs on a member already gone.
  dds::Reader<msg::PlantTracePubSubType> plant_trace_reader_;
  dds::Reader<msg::ForceTracePubSubType> force_trace_reader_;
  dds::Reader<msg::FeedforwardProfilePubSubType> feedforward_reader_;
  dds::Reader<msg::TrialSummaryPubSubType> summary_reader_;
  dds::Reader<msg::TrialControlPubSubType> control_reader_;
  std::vector<dds::Reader<msg::ComponentStatusPubSubType>> status_readers_;
};

}  // namespace mrlc::logger
