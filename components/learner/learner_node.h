// mrlc_learner: the learning law between trials, and the trial supervisor.
//
// Topics of robot r:
//   reads   mrlc/robot<r>/plant_trace      PlantTrace          trace        x_hat_k(j), j = 0..N, and
//                                                                           x_k(j), f_k(j) (summary only) <- plant
//           mrlc/robot<r>/force_trace      ForceTrace          trace        f_hat_k(j)             <- force_sensor
//           mrlc/robot<r>/status/<role>    ComponentStatus     status       READY before trial 0   <- plant, servo,
//           force_sensor, logger
//   writes  mrlc/robot<r>/feedforward      FeedforwardProfile  feedforward  m_k (late joiners get it) -> servo, logger
//           mrlc/robot<r>/trial_control    TrialControl        control      START(k), END(k), ABORT   -> plant, logger
//           mrlc/robot<r>/trial_summary    TrialSummary        control      per-trial figures          -> logger
// For each trial k: publish m_k, START(k); once every sample of the trial is in, compute w_hat (48) from
// the measured signals, m_{k+1} by (11), the summary with p_bar; save {k + 1, m_{k+1}} as the pending state
// <run-dir>/learner_state.next.csv; publish the summary and END(k). Once the logger reports trial k
// recorded, the pending state is committed (learner_state.csv), and trial k + 1 starts: until then the
// committed state keeps m_k, so that a crash of any role at any moment leaves a run that --resume completes
// (LearnerState, prepare_resume in run_files.h). The true plant state enters the summary's true-error and
// contact columns only, never the learning.
//
// The role's DDS node binds the learner kernel (mrlc/kernels/learner_kernel.h: the trial sequence, the
// assembly, the update) to its readers and writers, and adds what needs a clock or a file: the waits, the
// stall timeout, the pending and committed state (learner_node.cc). main.cc runs it (dds::run_role).
#pragma once

#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "mrlc/dds/node.h"
#include "mrlc/kernels/learner_kernel.h"
#include "mrlc/sample_checks.h"

namespace mrlc {

class LearnerNode {
 public:
  LearnerNode(const Config& config, dds::Node& node);

  /// The whole run: the peers, READY, then every trial (the resumed run's from its committed state); writes
  /// learner_timing.yaml. The exit status (0, or 1 when the peers were not ready or a trial was aborted);
  /// throws on an integrity error or a refused outcome.
  int run();

 private:
  /// A trace chunk: checked, then added to the trial whole, or rejected and counted.
  template <class Chunk, class Add>
  void add(const Chunk& chunk, Add&& add_to_assembler);

  bool wait_until_peers_ready();

  /// Trial k starts only once the logger has written (or given up) every trial before it. So the logger,
  /// the slowest reader, holds one trial in flight, well within the trace writers' KEEP_LAST 64 history
  /// (7 chunks a trial of 720 steps), and a completed trial is a recorded one: a role that dies (its
  /// unsent samples with it) can cost the trial in flight only. Once the logger reports trial k - 1
  /// recorded, the pending state {k, m_k} is committed. Waiting for the logger's (immediate) heartbeat costs
  /// a few ms a trial. A logger that makes no progress for the silence limit (30 s, or the pause tolerance
  /// + 10 s) is not waited for any longer, and the pending state stays pending (a resume runs trial k - 1
  /// again). False on a stop request.
  bool wait_for_logger(int k, const std::filesystem::path& run_dir);

  void start_trial(int k);

  /// Waits until the trial is complete. A trial that makes no progress (no step of it accepted) for the stall
  /// timeout is aborted.
  bool wait_for_trial(int k);

  void publish_control(int k, msg::TrialCommand command, const std::string& reason);

  void publish_summary(const TrialSummary& summary);

  const double control_period_s_;  // Delta: the run's simulated time in learner_timing.yaml
  const SampleChecks checks_;
  dds::Node& node_;
  std::mutex mutex_;  // the kernel's assembler is filled by the DDS callbacks
  std::condition_variable wake_;
  LearnerKernel kernel_;
  std::map<std::string, msg::ComponentState> peer_state_;
  std::uint32_t deadline_misses_ = 0;  // of the trial being assembled
  std::string integrity_error_;        // a conflicting duplicate: the run stops
  msg::FeedforwardProfile profile_;
  msg::TrialControl control_;
  msg::TrialSummary summary_;
  dds::Writer<msg::FeedforwardProfilePubSubType> profile_writer_;
  dds::Writer<msg::TrialControlPubSubType> control_writer_;
  dds::Writer<msg::TrialSummaryPubSubType> summary_writer_;
  dds::Reader<msg::PlantTracePubSubType> plant_trace_reader_;
  dds::Reader<msg::ForceTracePubSubType> force_trace_reader_;
  /// The heartbeats the learner reads (the role table's): it starts trial 0 once they all say READY.
  const std::vector<std::string_view> status_roles_ = dds::status_roles_read_by(dds::roles::kLearner);
  std::vector<dds::Reader<msg::ComponentStatusPubSubType>> status_readers_;
  int logger_done_ = 0;  // trials the logger has written or given up (its heartbeat's trial)
};

}  // namespace mrlc
