#include "mrlc/trial_assembly.h"

#include <utility>

namespace mrlc {

namespace {
constexpr int kStreams = 4;
int index(TrialAssembler::Stream s) { return static_cast<int>(s); }
}  // namespace

TrialAssembler::TrialAssembler(int steps, std::vector<Stream> required)
    : steps_(steps), required_(std::move(required)), seen_(kStreams), received_(kStreams, 0) {
  record_.resize(steps);
  record_.trial = -1;
  for (int s = 0; s < kStreams; ++s)
    seen_[static_cast<std::size_t>(s)].assign(static_cast<std::size_t>(samples(static_cast<Stream>(s))), false);
}

int TrialAssembler::samples(Stream stream) const { return stream == Stream::kCommand ? steps_ : steps_ + 1; }

void TrialAssembler::begin(int trial, const std::vector<Vec6>& desired, const FeedforwardProfile& feedforward) {
  record_.trial = trial;
  record_.desired = desired;
  record_.feedforward = feedforward;
  for (auto& flags : seen_) std::fill(flags.begin(), flags.end(), false);
  std::fill(received_.begin(), received_.end(), 0);
}

TrialAssembler::Verdict TrialAssembler::check(Stream stream, std::uint32_t trial, std::uint32_t step) {
  Verdict verdict = Verdict::kAccepted;
  if (record_.trial < 0 || trial != static_cast<std::uint32_t>(record_.trial)) {
    verdict = Verdict::kOtherTrial;
  } else if (step >= static_cast<std::uint32_t>(samples(stream))) {
    verdict = Verdict::kStepOutOfRange;
  } else if (seen_[static_cast<std::size_t>(index(stream))][step]) {
    verdict = Verdict::kDuplicate;
  }
  if (verdict != Verdict::kAccepted) {
    ++rejected_;
    return verdict;
  }
  seen_[static_cast<std::size_t>(index(stream))][step] = true;
  ++received_[static_cast<std::size_t>(index(stream))];
  return verdict;
}

TrialAssembler::Verdict TrialAssembler::check_chunk(Stream stream, std::uint32_t trial, std::uint32_t first,
                                                    std::uint32_t count) {
  Verdict verdict = Verdict::kAccepted;
  const auto end = static_cast<std::uint64_t>(first) + count;
  if (record_.trial < 0 || trial != static_cast<std::uint32_t>(record_.trial)) {
    verdict = Verdict::kOtherTrial;
  } else if (end > static_cast<std::uint64_t>(samples(stream))) {
    verdict = Verdict::kStepOutOfRange;
  } else {
    const auto& seen = seen_[static_cast<std::size_t>(index(stream))];
    for (std::uint64_t j = first; j < end; ++j)
      if (seen[j]) {
        verdict = Verdict::kDuplicate;
        break;
      }
  }
  if (verdict != Verdict::kAccepted) ++rejected_;
  return verdict;
}

TrialAssembler::Verdict TrialAssembler::add_joint_state(std::uint32_t trial, std::uint32_t step, const Vec6& measured) {
  const Verdict v = check(Stream::kJointState, trial, step);
  if (v == Verdict::kAccepted) record_.measured[step] = measured;
  return v;
}

TrialAssembler::Verdict TrialAssembler::add_force(std::uint32_t trial, std::uint32_t step, const Vec3& force) {
  const Verdict v = check(Stream::kForce, trial, step);
  if (v == Verdict::kAccepted) record_.force_measured[step] = force;
  return v;
}

TrialAssembler::Verdict TrialAssembler::add_plant_state(std::uint32_t trial, std::uint32_t step, const Vec6& true_state,
                                                        const Vec3& force_true) {
  const Verdict v = check(Stream::kPlantState, trial, step);
  if (v == Verdict::kAccepted) {
    record_.true_state[step] = true_state;
    record_.force_true[step] = force_true;
  }
  return v;
}

TrialAssembler::Verdict TrialAssembler::add_command(std::uint32_t trial, std::uint32_t step, const Vec3& command,
                                                    const Vec3& feedforward) {
  const Verdict v = check(Stream::kCommand, trial, step);
  if (v == Verdict::kAccepted) {
    record_.command[step] = command;
    record_.feedforward[step] = feedforward;
  }
  return v;
}

int TrialAssembler::missing(Stream stream) const {
  return samples(stream) - received_[static_cast<std::size_t>(index(stream))];
}

bool TrialAssembler::has(Stream stream, std::uint32_t step) const {
  const auto& seen = seen_[static_cast<std::size_t>(index(stream))];
  return step < seen.size() && seen[step];
}

bool TrialAssembler::complete() const {
  if (record_.trial < 0) return false;
  for (Stream s : required_)
    if (missing(s) != 0) return false;
  return true;
}

const char* describe(TrialAssembler::Verdict verdict) {
  switch (verdict) {
    case TrialAssembler::Verdict::kAccepted:
      return "accepted";
    case TrialAssembler::Verdict::kOtherTrial:
      return "not the trial being assembled";
    case TrialAssembler::Verdict::kStepOutOfRange:
      return "step out of range";
    case TrialAssembler::Verdict::kDuplicate:
      return "duplicate step";
    case TrialAssembler::Verdict::kConflict:
      return "integrity error: different values for steps already received";
  }
  return "?";
}

}  // namespace mrlc
