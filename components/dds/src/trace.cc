#include "mrlc/dds/trace.h"

#include "mrlc/dds/convert.h"

namespace mrlc::dds {

namespace {

using Verdict = TrialAssembler::Verdict;
using Stream = TrialAssembler::Stream;
constexpr auto kChunkRows = static_cast<std::size_t>(kTraceChunkSteps);

template <class Vector>
void append(std::vector<double>& sequence, const Vector& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) sequence.push_back(v[i]);
}

template <int Size>
Eigen::Matrix<double, Size, 1> row(const std::vector<double>& sequence, int r) {
  return Eigen::Map<const Eigen::Matrix<double, Size, 1>>(sequence.data() + static_cast<std::size_t>(r) * Size);
}

/// The first step is a chunk start of the trial, or the reason why not.
const char* start_error(std::uint32_t first, int steps) {
  if (first % msg::TRACE_CHUNK_STEPS != 0) return "chunk does not start at a multiple of TRACE_CHUNK_STEPS";
  if (first > static_cast<std::uint32_t>(steps)) return "chunk starts after step N";
  return nullptr;
}

bool holds(const std::vector<double>& sequence, int rows, int width) {
  return sequence.size() == static_cast<std::size_t>(rows) * static_cast<std::size_t>(width);
}

}  // namespace

void start_chunk(msg::PlantTrace& chunk, std::uint32_t robot_id, std::uint32_t trial, std::uint32_t first) {
  stamp(chunk, robot_id, trial, first);
  chunk.deadline_misses(0);
  // Capacity for a full chunk (a no-op after the first): appending never allocates.
  for (auto* sequence : {&chunk.measured(), &chunk.true_state()}) {
    sequence->clear();
    sequence->reserve(kChunkRows * kState);
  }
  for (auto* sequence : {&chunk.force_true(), &chunk.command(), &chunk.feedforward()}) {
    sequence->clear();
    sequence->reserve(kChunkRows * kJoints);
  }
  chunk.held().clear();
  chunk.held().reserve(kChunkRows);
}

void start_chunk(msg::ForceTrace& chunk, std::uint32_t robot_id, std::uint32_t trial, std::uint32_t first) {
  stamp(chunk, robot_id, trial, first);
  chunk.force().clear();
  chunk.force().reserve(kChunkRows * kJoints);
}

void append_state(msg::PlantTrace& chunk, const Vec6& measured, const Vec6& true_state, const Vec3& force_true) {
  append(chunk.measured(), measured);
  append(chunk.true_state(), true_state);
  append(chunk.force_true(), force_true);
}

void append_command(msg::PlantTrace& chunk, const Vec3& command, const Vec3& feedforward, bool held) {
  append(chunk.command(), command);
  append(chunk.feedforward(), feedforward);
  chunk.held().push_back(held ? 1 : 0);
}

void append_force(msg::ForceTrace& chunk, const Vec3& force) { append(chunk.force(), force); }

Vec3 true_force(const msg::PlantTrace& chunk, int r) { return row<kJoints>(chunk.force_true(), r); }

const char* shape_error(const msg::PlantTrace& chunk, int steps) {
  if (const char* why = start_error(chunk.step(), steps)) return why;
  const int first = static_cast<int>(chunk.step());
  const int states = chunk_states(first, steps), commands = chunk_commands(first, steps);
  if (!holds(chunk.measured(), states, kState) || !holds(chunk.true_state(), states, kState) ||
      !holds(chunk.force_true(), states, kJoints))
    return "state sequences of the wrong length for the chunk";
  if (!holds(chunk.command(), commands, kJoints) || !holds(chunk.feedforward(), commands, kJoints) ||
      chunk.held().size() != static_cast<std::size_t>(commands))
    return "command sequences of the wrong length for the chunk";
  return nullptr;
}

const char* shape_error(const msg::ForceTrace& chunk, int steps) {
  if (const char* why = start_error(chunk.step(), steps)) return why;
  if (!holds(chunk.force(), chunk_states(static_cast<int>(chunk.step()), steps), kJoints))
    return "force sequence of the wrong length for the chunk";
  return nullptr;
}

namespace {

/// A chunk for steps already received: kDuplicate if every such step holds the same values (a repeat,
/// harmless), kConflict if one differs.
Verdict compare(const msg::PlantTrace& chunk, const TrialAssembler& assembler, bool with_commands) {
  const TrialRecord& r = assembler.record();
  for (std::uint32_t i = 0; i < chunk.measured().size() / kState; ++i) {
    const std::uint32_t j = chunk.step() + i;
    const int at = static_cast<int>(i);
    if (assembler.has(Stream::kJointState, j) && r.measured[j] != row<kState>(chunk.measured(), at))
      return Verdict::kConflict;
    if (assembler.has(Stream::kPlantState, j) &&
        (r.true_state[j] != row<kState>(chunk.true_state(), at) || r.force_true[j] != true_force(chunk, at)))
      return Verdict::kConflict;
  }
  if (with_commands)
    for (std::uint32_t i = 0; i < chunk.command().size() / kJoints; ++i) {
      const std::uint32_t j = chunk.step() + i;
      const int at = static_cast<int>(i);
      if (assembler.has(Stream::kCommand, j) && (r.command[j] != row<kJoints>(chunk.command(), at) ||
                                                 r.feedforward[j] != row<kJoints>(chunk.feedforward(), at)))
        return Verdict::kConflict;
    }
  return Verdict::kDuplicate;
}

Verdict compare(const msg::ForceTrace& chunk, const TrialAssembler& assembler) {
  for (std::uint32_t i = 0; i < chunk.force().size() / kJoints; ++i) {
    const std::uint32_t j = chunk.step() + i;
    if (assembler.has(Stream::kForce, j) &&
        assembler.record().force_measured[j] != row<kJoints>(chunk.force(), static_cast<int>(i)))
      return Verdict::kConflict;
  }
  return Verdict::kDuplicate;
}

}  // namespace

TrialAssembler::Verdict add_chunk(const msg::PlantTrace& chunk, TrialAssembler& assembler, bool with_commands) {
  const auto states = static_cast<std::uint32_t>(chunk.measured().size() / kState);
  const auto commands = static_cast<std::uint32_t>(chunk.command().size() / kJoints);
  for (const Stream stream : {Stream::kJointState, Stream::kPlantState})
    if (const Verdict v = assembler.check_chunk(stream, chunk.trial(), chunk.step(), states); v != Verdict::kAccepted)
      return v == Verdict::kDuplicate ? compare(chunk, assembler, with_commands) : v;
  if (with_commands)
    if (const Verdict v = assembler.check_chunk(Stream::kCommand, chunk.trial(), chunk.step(), commands);
        v != Verdict::kAccepted)
      return v == Verdict::kDuplicate ? compare(chunk, assembler, with_commands) : v;
  for (std::uint32_t r = 0; r < states; ++r) {
    const std::uint32_t j = chunk.step() + r;
    const int i = static_cast<int>(r);
    assembler.add_joint_state(chunk.trial(), j, row<kState>(chunk.measured(), i));
    assembler.add_plant_state(chunk.trial(), j, row<kState>(chunk.true_state(), i),
                              row<kJoints>(chunk.force_true(), i));
  }
  if (with_commands)
    for (std::uint32_t r = 0; r < commands; ++r)
      assembler.add_command(chunk.trial(), chunk.step() + r, row<kJoints>(chunk.command(), static_cast<int>(r)),
                            row<kJoints>(chunk.feedforward(), static_cast<int>(r)));
  return Verdict::kAccepted;
}

TrialAssembler::Verdict add_chunk(const msg::ForceTrace& chunk, TrialAssembler& assembler) {
  const auto states = static_cast<std::uint32_t>(chunk.force().size() / kJoints);
  if (const Verdict v = assembler.check_chunk(Stream::kForce, chunk.trial(), chunk.step(), states);
      v != Verdict::kAccepted)
    return v == Verdict::kDuplicate ? compare(chunk, assembler) : v;
  for (std::uint32_t r = 0; r < states; ++r)
    assembler.add_force(chunk.trial(), chunk.step() + r, row<kJoints>(chunk.force(), static_cast<int>(r)));
  return Verdict::kAccepted;
}

const char* content_error(const msg::PlantTrace& chunk, const SampleChecks& checks) {
  for (const auto* values : {&chunk.true_state(), &chunk.force_true(), &chunk.command(), &chunk.feedforward()})
    if (const char* why = non_finite_error(values->data(), values->size())) return why;
  const std::size_t rows = chunk.measured().size() / kState;
  for (std::size_t r = 0; r < rows; ++r)
    if (const char* why = checks.measured_state(Eigen::Map<const Vec6>(chunk.measured().data() + kState * r)))
      return why;
  return nullptr;
}

const char* content_error(const msg::ForceTrace& chunk, const SampleChecks&) {
  return non_finite_error(chunk.force().data(), chunk.force().size());
}

}  // namespace mrlc::dds
