// Assembling one trial's record from samples that arrive one by one, possibly from several processes.
//
// The learner and the logger receive the joint states, forces, true plant states and commands of a trial
// as separate samples. A sample is accepted only if it belongs to the trial being assembled, its step is
// in range and it has not been seen yet; anything else is rejected and counted, never used. A sample for a
// step already received is a duplicate if it is the same, a conflict if it differs (two writers: an
// integrity error the caller stops on, see components/dds trace.h). The record is
// complete when every step of every stream that is asked for has arrived. Samples that carry a chunk of
// consecutive steps (the trace topics) are checked whole first (check_chunk), so that a chunk is used
// entirely or not at all.
#pragma once

#include <cstdint>
#include <vector>

#include "mrlc/trial_record.h"
#include "mrlc/types.h"

namespace mrlc {

class TrialAssembler {
 public:
  enum class Stream { kJointState, kForce, kPlantState, kCommand };
  enum class Verdict { kAccepted, kOtherTrial, kStepOutOfRange, kDuplicate, kConflict };

  /// streams: which of them must be complete; steps: N.
  TrialAssembler(int steps, std::vector<Stream> required);

  /// Starts assembling trial k: desired trajectory x_d(0..N) and the feedforward m_k in use.
  void begin(int trial, const std::vector<Vec6>& desired, const FeedforwardProfile& feedforward);

  Verdict add_joint_state(std::uint32_t trial, std::uint32_t step, const Vec6& measured);
  Verdict add_force(std::uint32_t trial, std::uint32_t step, const Vec3& force_measured);
  Verdict add_plant_state(std::uint32_t trial, std::uint32_t step, const Vec6& true_state, const Vec3& force_true);
  Verdict add_command(std::uint32_t trial, std::uint32_t step, const Vec3& command, const Vec3& feedforward);

  /// Whether `count` samples of a stream for the steps first .. first + count - 1 would all be accepted.
  /// Adds nothing; a refusal is counted as one rejection.
  Verdict check_chunk(Stream stream, std::uint32_t trial, std::uint32_t first, std::uint32_t count);

  /// Whether the sample of a stream for a step of the trial being assembled has been received.
  bool has(Stream stream, std::uint32_t step) const;
  bool complete() const;
  /// How many samples of a stream are still missing.
  int missing(Stream stream) const;
  int trial() const { return record_.trial; }
  const TrialRecord& record() const { return record_; }
  TrialRecord& record() { return record_; }
  std::uint64_t rejected() const { return rejected_; }

 private:
  Verdict check(Stream stream, std::uint32_t trial, std::uint32_t step);
  int samples(Stream stream) const;  // N + 1 states, N commands

  int steps_;
  std::vector<Stream> required_;
  TrialRecord record_;
  std::vector<std::vector<bool>> seen_;  // per stream, per step
  std::vector<int> received_;
  std::uint64_t rejected_ = 0;
};

/// "accepted", "not the trial being assembled", ...: for logs.
const char* describe(TrialAssembler::Verdict verdict);

}  // namespace mrlc
