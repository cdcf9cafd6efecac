// The trace chunks: every state and command of a trial lands in exactly one chunk, a chunk of the wrong
// shape is refused, and an accepted chunk gives the assembler the same record as the per-step samples.
#include <gtest/gtest.h>

#include <limits>

#include "mrlc/dds/trace.h"

namespace mrlc::dds {
namespace {

using Stream = TrialAssembler::Stream;
using Verdict = TrialAssembler::Verdict;

/// The chunks a writer publishes for a trial of `steps` steps, filled with values that name their step.
std::vector<msg::PlantTrace> plant_chunks(int steps, std::uint32_t trial) {
  std::vector<msg::PlantTrace> chunks;
  for (int first = 0; first <= steps; first += kTraceChunkSteps) {
    msg::PlantTrace chunk;
    start_chunk(chunk, 1, trial, static_cast<std::uint32_t>(first));
    for (int j = first; j < first + chunk_states(first, steps); ++j)
      append_state(chunk, Vec6::Constant(j), Vec6::Constant(-j), Vec3::Constant(0.5 * j));
    for (int j = first; j < first + chunk_commands(first, steps); ++j)
      append_command(chunk, Vec3::Constant(10.0 * j), Vec3::Constant(0.1 * j), j % 7 == 0);
    chunks.push_back(chunk);
  }
  return chunks;
}

TrialAssembler assembler_for(int steps, std::uint32_t trial) {
  TrialAssembler a(steps, {Stream::kJointState, Stream::kPlantState, Stream::kCommand, Stream::kForce});
  a.begin(static_cast<int>(trial), std::vector<Vec6>(static_cast<std::size_t>(steps) + 1, Vec6::Zero()),
          FeedforwardProfile(static_cast<std::size_t>(steps), Vec3::Zero()));
  return a;
}

TEST(TraceChunks, CoverEveryStateAndCommandOnce) {
  for (const int steps : {1, 127, 128, 129, 255, 256, 720}) {
    int states = 0, commands = 0;
    for (int first = 0; first <= steps; first += kTraceChunkSteps) {
      EXPECT_GE(chunk_states(first, steps), 1) << "no empty chunk, N = " << steps;
      states += chunk_states(first, steps);
      commands += chunk_commands(first, steps);
    }
    EXPECT_EQ(states, steps + 1) << "N = " << steps;
    EXPECT_EQ(commands, steps) << "N = " << steps;
  }
  EXPECT_EQ(chunk_states(640, 720), 81);
  EXPECT_EQ(chunk_commands(640, 720), 80);
  EXPECT_EQ(chunk_commands(256, 256), 0) << "the last chunk of N = 256 holds x(N) only";
}

TEST(TraceChunks, AssembleTheSameRecordAsPerStepSamples) {
  constexpr int kSteps = 300;
  TrialAssembler a = assembler_for(kSteps, 4);
  for (const msg::PlantTrace& chunk : plant_chunks(kSteps, 4)) {
    ASSERT_EQ(shape_error(chunk, kSteps), nullptr);
    ASSERT_EQ(add_chunk(chunk, a, true), Verdict::kAccepted);
  }
  for (int first = 0; first <= kSteps; first += kTraceChunkSteps) {
    msg::ForceTrace chunk;
    start_chunk(chunk, 1, 4, static_cast<std::uint32_t>(first));
    for (int j = first; j < first + chunk_states(first, kSteps); ++j) append_force(chunk, Vec3::Constant(2.0 * j));
    ASSERT_EQ(shape_error(chunk, kSteps), nullptr);
    ASSERT_EQ(add_chunk(chunk, a), Verdict::kAccepted);
  }
  ASSERT_TRUE(a.complete());
  for (const int j : {0, 127, 128, 299, 300}) {
    EXPECT_EQ(a.record().measured[static_cast<std::size_t>(j)], Vec6::Constant(j));
    EXPECT_EQ(a.record().true_state[static_cast<std::size_t>(j)], Vec6::Constant(-j));
    EXPECT_EQ(a.record().force_true[static_cast<std::size_t>(j)], Vec3::Constant(0.5 * j));
    EXPECT_EQ(a.record().force_measured[static_cast<std::size_t>(j)], Vec3::Constant(2.0 * j));
  }
  EXPECT_EQ(a.record().command[299], Vec3::Constant(2990.0));
  EXPECT_EQ(a.record().feedforward[128], Vec3::Constant(12.8));
  EXPECT_EQ(a.rejected(), 0u);
}

TEST(TraceChunks, RefusesTheWrongShape) {
  constexpr int kSteps = 300;
  msg::PlantTrace good = plant_chunks(kSteps, 0)[2];  // steps 256..300: 45 states, 44 commands
  ASSERT_EQ(shape_error(good, kSteps), nullptr);
  msg::PlantTrace bad = good;
  bad.step(255);
  EXPECT_NE(shape_error(bad, kSteps), nullptr) << "not a chunk start";
  bad = good;
  bad.step(384);
  EXPECT_NE(shape_error(bad, kSteps), nullptr) << "after step N";
  bad = good;
  bad.measured().pop_back();
  EXPECT_NE(shape_error(bad, kSteps), nullptr) << "a state row cut short";
  bad = good;
  append_command(bad, Vec3::Zero(), Vec3::Zero(), false);
  EXPECT_NE(shape_error(bad, kSteps), nullptr) << "a command for step N";
  bad = good;
  bad.held().pop_back();
  EXPECT_NE(shape_error(bad, kSteps), nullptr) << "a held flag missing";
  EXPECT_NE(shape_error(good, 299), nullptr) << "a chunk of another trial length";
  msg::ForceTrace force;
  start_chunk(force, 1, 0, 0);
  append_force(force, Vec3::Zero());
  EXPECT_NE(shape_error(force, kSteps), nullptr) << "one force where 128 belong";
}

TEST(TraceChunks, AChunkThatStartsBetweenChunkStartsIsRefusedEvenWithTheLengthsOfItsPlace) {
  constexpr int kSteps = 300;
  for (const int first : {5, 127, 129}) {
    msg::PlantTrace chunk;
    start_chunk(chunk, 1, 0, static_cast<std::uint32_t>(first));
    for (int j = 0; j < chunk_states(first, kSteps); ++j) append_state(chunk, Vec6::Zero(), Vec6::Zero(), Vec3::Zero());
    for (int j = 0; j < chunk_commands(first, kSteps); ++j) append_command(chunk, Vec3::Zero(), Vec3::Zero(), false);
    const char* why = shape_error(chunk, kSteps);
    ASSERT_NE(why, nullptr) << "a plant chunk at step " << first;
    EXPECT_STREQ(why, "chunk does not start at a multiple of TRACE_CHUNK_STEPS");
    msg::ForceTrace force;
    start_chunk(force, 1, 0, static_cast<std::uint32_t>(first));
    for (int j = 0; j < chunk_states(first, kSteps); ++j) append_force(force, Vec3::Zero());
    EXPECT_NE(shape_error(force, kSteps), nullptr) << "a force chunk at step " << first;
  }
}

TEST(TraceChunks, AChunksValuesAreCheckedRowByRowMeasuredPositionsAgainstTheWorkspace) {
  PlantConfig plant;  // joint limits (-0.2, 0, 0.3) .. (0.1, 2.9, 2.6): the workspace ends at 0.4 m for joint 1
  const SampleChecks checks(plant);
  constexpr int kSteps = 300;
  msg::PlantTrace inside;
  start_chunk(inside, 1, 0, 0);
  for (int j = 0; j < chunk_states(0, kSteps); ++j)
    append_state(inside, (Vec6() << 0.0, 1.0, 1.0, 1e3, -1e3, 5.0).finished(), Vec6::Constant(1e3), Vec3::Zero());
  for (int j = 0; j < chunk_commands(0, kSteps); ++j)
    append_command(inside, Vec3::Constant(1e6), Vec3::Constant(-1e6), false);
  ASSERT_EQ(shape_error(inside, kSteps), nullptr);
  EXPECT_EQ(content_error(inside, checks), nullptr) << "true states, velocities and commands are only finite";
  for (const int row : {0, 64, 127}) {
    msg::PlantTrace outside = inside;
    outside.measured()[static_cast<std::size_t>(6 * row)] = 0.41;  // joint 1 past 0.1 + 0.3
    EXPECT_STREQ(content_error(outside, checks),
                 "a joint position outside the workspace (the joint limits widened by their span)")
        << "row " << row;
  }
  msg::PlantTrace nan = inside;
  nan.feedforward().back() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(content_error(nan, checks), nullptr) << "the last feedforward value";
  msg::ForceTrace force;
  start_chunk(force, 1, 0, 0);
  for (int j = 0; j < chunk_states(0, kSteps); ++j) append_force(force, Vec3(1e4, 0.0, -1e4));
  EXPECT_EQ(content_error(force, checks), nullptr);
  force.force()[5] = std::numeric_limits<double>::infinity();
  EXPECT_NE(content_error(force, checks), nullptr);
}

TEST(TraceChunks, AChunkIsUsedWholeOrNotAtAll) {
  constexpr int kSteps = 300;
  TrialAssembler a = assembler_for(kSteps, 4);
  const std::vector<msg::PlantTrace> chunks = plant_chunks(kSteps, 4);
  ASSERT_EQ(a.add_command(4, 200, Vec3::Constant(7.0), Vec3::Zero()), Verdict::kAccepted);
  EXPECT_EQ(add_chunk(chunks[1], a, true), Verdict::kConflict) << "its command 200 differs from the one received";
  EXPECT_EQ(a.missing(Stream::kJointState), kSteps + 1) << "no state of the refused chunk was used";
  EXPECT_EQ(a.record().command[200], Vec3::Constant(7.0));
  EXPECT_EQ(add_chunk(chunks[1], a, false), Verdict::kAccepted) << "without its commands it fits";
  EXPECT_EQ(add_chunk(plant_chunks(kSteps, 5)[0], a, true), Verdict::kOtherTrial);
  EXPECT_EQ(a.rejected(), 2u);
}

TEST(TraceChunks, ARepeatedChunkIsADuplicateADifferentOneAConflict) {
  constexpr int kSteps = 300;
  TrialAssembler a = assembler_for(kSteps, 2);
  const std::vector<msg::PlantTrace> chunks = plant_chunks(kSteps, 2);
  ASSERT_EQ(add_chunk(chunks[0], a, true), Verdict::kAccepted);
  EXPECT_EQ(add_chunk(chunks[0], a, true), Verdict::kDuplicate) << "the same values again: harmless";
  // One value changed in each part of the chunk, in turn: a second writer.
  using Part = std::vector<double>& (*)(msg::PlantTrace&);
  for (Part part : {Part([](msg::PlantTrace& c) -> std::vector<double>& { return c.measured(); }),
                    Part([](msg::PlantTrace& c) -> std::vector<double>& { return c.true_state(); }),
                    Part([](msg::PlantTrace& c) -> std::vector<double>& { return c.force_true(); }),
                    Part([](msg::PlantTrace& c) -> std::vector<double>& { return c.command(); }),
                    Part([](msg::PlantTrace& c) -> std::vector<double>& { return c.feedforward(); })}) {
    msg::PlantTrace forged = chunks[0];
    std::vector<double>& values = part(forged);
    values[values.size() - 1] += 1e-12;
    EXPECT_EQ(add_chunk(forged, a, true), Verdict::kConflict);
  }
  msg::PlantTrace forged = chunks[0];
  forged.command()[0] += 1.0;
  EXPECT_EQ(add_chunk(forged, a, false), Verdict::kDuplicate) << "a reader without commands does not compare them";
  EXPECT_EQ(a.record().measured[5], Vec6::Constant(5)) << "the first chunk's values stay";

  msg::ForceTrace force;
  start_chunk(force, 1, 2, 0);
  for (int j = 0; j < kTraceChunkSteps; ++j) append_force(force, Vec3::Constant(j));
  ASSERT_EQ(add_chunk(force, a), Verdict::kAccepted);
  EXPECT_EQ(add_chunk(force, a), Verdict::kDuplicate);
  force.force()[7] = -1.0;
  EXPECT_EQ(add_chunk(force, a), Verdict::kConflict);
}

}  // namespace
}  // namespace mrlc::dds

// MatchedSet (matched_set.h): the matched endpoints kept from the matched-status callbacks, also when a
// callback's count change reads 0 (reset by a status query in between), which lost a match under load.
#include "mrlc/dds/matched_set.h"

namespace mrlc::dds {
namespace {

eprosima::fastrtps::rtps::InstanceHandle_t handle_of(std::uint8_t id) {
  eprosima::fastrtps::rtps::GUID_t guid;
  guid.guidPrefix.value[0] = id;
  guid.entityId.value[3] = 0x04;
  return eprosima::fastrtps::rtps::InstanceHandle_t(guid);
}

TEST(MatchedSet, KeepsEveryMatchAlsoWhenTheChangeReadsZero) {
  MatchedSet set;
  set.update(handle_of(1), +1, 1);
  set.update(handle_of(2), 0, 2);  // the change was reset by a get_*_matched_status() in between
  ASSERT_EQ(set.snapshot().size(), 2u) << "the total says the second reader came";
  set.update(handle_of(2), 0, 2);  // a repeated callback adds nothing
  EXPECT_EQ(set.snapshot().size(), 2u);
  set.update(handle_of(1), 0, 1);  // it went, the change reset again
  ASSERT_EQ(set.snapshot().size(), 1u);
  EXPECT_EQ(set.snapshot()[0].guidPrefix.value[0], 2);
  set.update(handle_of(2), -1, 0);
  EXPECT_TRUE(set.snapshot().empty());
}

}  // namespace
}  // namespace mrlc::dds
