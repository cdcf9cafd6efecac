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
//   run.mcap       with recording.mcap: true, every sample of every topic read here (the status topics too),
//                  as it travelled, for Foxglove Studio and the MCAP tools (run_recording.h); metadata.yaml's
//                  mcap block counts its messages per topic
//
// The DDS adapter of the logger kernel (mrlc/kernels/logger_kernel.h: the slots, the assembly, the give-up
// policy, what is written): LoggerNode binds it to these readers and adds the clock, the files (LoggerFiles,
// LoggerMetadata), the table and the heartbeat; logger_node.cc defines it, main.cc runs it (dds::run_role).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "mrlc/component.h"
#include "mrlc/dds/node.h"
#include "mrlc/kernels/logger_kernel.h"
#include "mrlc/run_files.h"
#include "mrlc/sample_checks.h"
#include "run_recording.h"
#include "run_status.h"

namespace YAML {
class Emitter;
}  // namespace YAML

namespace mrlc {

/// What the run recorded, for metadata.yaml: the kernel's counts and trials, and what only the DDS node knows.
struct LoggerReport {
  RunStatus status;  ///< running until the run ends
  LoggerKernel::Report recorded;
  std::uint64_t intruder_samples = 0;  ///< this logger's samples from writers not of this run (dds/peers.h)
  std::map<std::string, std::uint64_t> rejected_by_role;  ///< the other roles' heartbeats: samples rejected
  std::optional<McapReport> mcap;                         ///< run.mcap, when recording.mcap is on
};

/// metadata.yaml: written at the start, rewritten at the end (YAML by yaml-cpp's emitter).
class LoggerMetadata {
 public:
  LoggerMetadata(std::filesystem::path path, const component::Options& options, const LoadedConfig& loaded,
                 std::string executable);

  void write_start() const;
  void write_end(const LoggerReport& report) const;

 private:
  void common(YAML::Emitter& out) const;
  void write(const YAML::Emitter& out) const;

  std::filesystem::path path_;
  component::Options options_;
  std::vector<std::string> sources_;
  std::uint64_t seed_;
  int trials_;
  int steps_;
  std::string executable_;
  std::string start_;
};

/// The run directory's CSV files (summary.csv, steps.csv) and the live table.
class LoggerFiles {
 public:
  /// append: continue the files of a resumed run.
  LoggerFiles(const std::filesystem::path& dir, bool append);

  /// The trial's steps.csv rows, then its summary row, on disk; throws (files cut back) on a write error.
  void write(const LoggerKernel::Written& trial);

 private:
  TrialFiles files_;
  bool header_printed_ = false;
};

/// Where the logger's recording starts.
struct LoggerStart {
  bool resuming = false;
  int first_trial = 0;
  /// A resumed run: the recording of its earlier part (run.until-trial-K.mcap), whose trials before K the
  /// new run.mcap carries over; empty if there is none.
  std::filesystem::path earlier_recording;
};

/// Readies the run directory. One that holds trials, or a learner state, is a run to resume (mrlc_launch --resume
/// has made its files agree): the logger appends from the learner's next trial, under the same configuration
/// only; the first part's metadata.yaml and run.mcap stay, renamed *.until-trial-K.* (keep_until_trial), and
/// the new run.mcap starts with the earlier trials of the first one found under that name. Any other directory
/// is a new run. Throws with the reason when the directory cannot be recorded into.
LoggerStart prepare_logger_directory(const std::filesystem::path& dir, const LoadedConfig& loaded);

/// run.mcap's channels (McapChannel order): each topic read here, its type and its writer profile's QoS as
/// channel metadata (the dds.* keys of mrlc_topic record, which mrlc_topic play reads back).
std::vector<RunRecording::ChannelSpec> recording_channels(dds::Node& node);

/// This executable's path (metadata.yaml).
std::string executable_path(const char* argv0);

/// The DDS binding of the logger kernel. The callbacks (Fast DDS threads) check a sample, hand it to the
/// kernel and wake the main thread; the main thread writes the trials, in order, as the kernel says.
class LoggerNode {
 public:
  /// first_trial: where a resumed run continues (0 for a new run). recording: run.mcap, or null.
  LoggerNode(const Config& config, dds::Node& node, LoggerFiles& files, LoggerReport& report, int first_trial,
             RunRecording* recording = nullptr);

  /// Waits for the peers, then records until the last trial is written or a stop is requested.
  /// Returns the exit status.
  int run();

 private:
  using Clock = LoggerKernel::Clock;
  using Topic = RecordedTopic;

  // ---- DDS callbacks (Fast DDS threads): record, check, hand to the kernel, wake the main thread.

  /// Every sample the callbacks get goes to run.mcap first, as it came, whatever the kernel makes of it
  /// (its own lock: never with mutex_ held).
  template <class PubSubT>
  void record(McapChannel channel, const typename PubSubT::type& sample, const dds::fdds::SampleInfo& info);
  template <class Chunk, class Add>
  void on_chunk(Topic topic, const Chunk& chunk, Add&& add);
  void on_profile(const msg::FeedforwardProfile& profile);
  void on_summary(const msg::TrialSummary& summary);
  void on_control(const msg::TrialControl& control);
  template <class Sample>
  void rejected(Topic topic, const Sample& sample, const char* why);

  // ---- Main thread, mutex held unless said otherwise.

  /// The heartbeat's trial is the number of trials written or given up: the learner starts trial k only
  /// once it is k, so that this logger never falls the 9 trials behind that the trace writers'
  /// KEEP_LAST 64 history would cost it chunks. Published at once, not at the next period.
  void report_progress();
  void gave_up(const LoggerKernel::Action& action);
  /// Writes trial next_trial(), whose record is complete and whose summary is in. The files are written with
  /// the mutex released: the kernel leaves the slot alone meanwhile and refuses the trial's samples.
  void write(std::unique_lock<std::mutex>& lock);
  /// On a stop: writes, in order, every trial that is complete; a trial in the way is given up, and the
  /// trials left in flight are reported.
  void write_pending_at_stop(std::unique_lock<std::mutex>& lock);
  void log_summary(double wall_s);

  const int steps_;
  const int trials_;
  const SampleChecks checks_;
  dds::Node& node_;
  LoggerFiles& files_;
  LoggerReport& report_;
  RunRecording* recording_;  // run.mcap, or null
  std::mutex mutex_;         // the kernel's inputs come from the DDS callbacks, its outputs go to the main thread
  std::condition_variable wake_;
  LoggerKernel kernel_;
  FeedforwardProfile profile_;  // a received profile, converted
  bool learner_done_ = false;   // the learner heard that every trial is recorded (its STOPPING heartbeat)

  // Last: destroyed first, so that no callback runs on a member already gone.
  dds::Reader<msg::PlantTracePubSubType> plant_trace_reader_;
  dds::Reader<msg::ForceTracePubSubType> force_trace_reader_;
  dds::Reader<msg::FeedforwardProfilePubSubType> feedforward_reader_;
  dds::Reader<msg::TrialSummaryPubSubType> summary_reader_;
  dds::Reader<msg::TrialControlPubSubType> control_reader_;
  std::vector<dds::Reader<msg::ComponentStatusPubSubType>> status_readers_;
};

}  // namespace mrlc
