// The trace topics: one trial's per-step signals in chunks of TRACE_CHUNK_STEPS steps (idl/mrlc.idl,
// PlantTrace and ForceTrace), for the readers that need whole trials (learner, logger) rather than each
// step as it happens.
//
// Chunk c of a trial of N steps starts at step c * S (S = TRACE_CHUNK_STEPS) and holds the states of the
// steps c * S .. min((c + 1) * S, N + 1) - 1 and the commands of those below N. The writers fill a chunk
// row by row in place (the sequences keep their capacity: no allocation after the first chunk); the
// readers check a chunk's shape, then let the TrialAssembler check its steps, and use it whole or not at all.
#pragma once

#include <mrlc_idl/mrlc.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "mrlc/sample_checks.h"
#include "mrlc/trial_assembly.h"
#include "mrlc/types.h"

namespace mrlc::dds {

constexpr int kTraceChunkSteps = static_cast<int>(msg::TRACE_CHUNK_STEPS);

/// States in the chunk that starts at step `first` of a trial of `steps` steps (states 0..N).
inline int chunk_states(int first, int steps) { return std::max(0, std::min(kTraceChunkSteps, steps + 1 - first)); }
/// Commands in that chunk (commands 0..N-1).
inline int chunk_commands(int first, int steps) { return std::max(0, std::min(kTraceChunkSteps, steps - first)); }

/// Empties a chunk and stamps it as the one of `trial` starting at `first`.
void start_chunk(msg::PlantTrace& chunk, std::uint32_t robot_id, std::uint32_t trial, std::uint32_t first);
void start_chunk(msg::ForceTrace& chunk, std::uint32_t robot_id, std::uint32_t trial, std::uint32_t first);

/// Appends the state of the next step of the chunk.
void append_state(msg::PlantTrace& chunk, const Vec6& measured, const Vec6& true_state, const Vec3& force_true);
/// Appends the command applied at the next command step of the chunk; held: it is the last one again, the
/// step's own command came late (realtime mode).
void append_command(msg::PlantTrace& chunk, const Vec3& command, const Vec3& feedforward, bool held);
void append_force(msg::ForceTrace& chunk, const Vec3& force);

/// The true contact force of row r (step chunk.step() + r) of a chunk of the right shape.
Vec3 true_force(const msg::PlantTrace& chunk, int r);

/// Why a received chunk cannot be one of a trial of `steps` steps (a step that is no chunk start, or
/// sequence lengths that do not match it), or nullptr when its shape is right.
const char* shape_error(const msg::PlantTrace& chunk, int steps);
const char* shape_error(const msg::ForceTrace& chunk, int steps);

/// Why the values of a chunk of the right shape cannot be used (sample_checks.h: a non-finite value, a
/// measured position outside the workspace), or nullptr.
const char* content_error(const msg::PlantTrace& chunk, const SampleChecks& checks);
const char* content_error(const msg::ForceTrace& chunk, const SampleChecks& checks);

/// Why a received chunk cannot be used by robot `robot_id` in a trial of `steps` steps (another robot's,
/// shape_error, or content_error), or nullptr.
template <class Chunk>
const char* chunk_error(const Chunk& chunk, std::uint32_t robot_id, int steps, const SampleChecks& checks) {
  if (chunk.robot_id() != robot_id) return "chunk of another robot";
  if (const char* why = shape_error(chunk, steps)) return why;
  return content_error(chunk, checks);
}

/// Adds a chunk of the right shape to the trial being assembled: measured and true states, and the
/// commands with their feedforward if `with_commands`. Nothing is added unless every step is accepted;
/// the verdict is the first refusal, or kAccepted. For steps already received: kDuplicate if the chunk
/// repeats their values, kConflict (an integrity error: the caller stops) if it differs.
TrialAssembler::Verdict add_chunk(const msg::PlantTrace& chunk, TrialAssembler& assembler, bool with_commands);
TrialAssembler::Verdict add_chunk(const msg::ForceTrace& chunk, TrialAssembler& assembler);

}  // namespace mrlc::dds
