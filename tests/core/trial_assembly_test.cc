// Assembling a trial from samples: what belongs is used, anything else is rejected and counted.
#include <gtest/gtest.h>

#include "mrlc/trial_assembly.h"

namespace mrlc {
namespace {

using Stream = TrialAssembler::Stream;
using Verdict = TrialAssembler::Verdict;

constexpr int kSteps = 4;

TrialAssembler make() {
  TrialAssembler assembler(kSteps, {Stream::kJointState, Stream::kForce});
  assembler.begin(2, std::vector<Vec6>(kSteps + 1, Vec6::Zero()), FeedforwardProfile(kSteps, Vec3::Zero()));
  return assembler;
}

TEST(TrialAssembler, CompleteWhenEveryRequiredSampleArrivedInAnyOrder) {
  TrialAssembler assembler = make();
  for (int j = kSteps; j >= 0; --j) {
    EXPECT_FALSE(assembler.complete());
    EXPECT_EQ(assembler.add_joint_state(2, static_cast<std::uint32_t>(j), Vec6::Constant(j)), Verdict::kAccepted);
    EXPECT_EQ(assembler.add_force(2, static_cast<std::uint32_t>(j), Vec3::Constant(-j)), Verdict::kAccepted);
  }
  EXPECT_TRUE(assembler.complete()) << "plant states and commands were not required";
  EXPECT_EQ(assembler.record().measured[3], Vec6::Constant(3));
  EXPECT_EQ(assembler.record().force_measured[1], Vec3::Constant(-1));
  EXPECT_EQ(assembler.rejected(), 0u);
}

TEST(TrialAssembler, RejectsOtherTrialsOutOfRangeStepsAndDuplicatesWithoutUsingThem) {
  TrialAssembler assembler = make();
  EXPECT_EQ(assembler.add_joint_state(1, 0, Vec6::Constant(9)), Verdict::kOtherTrial);
  EXPECT_EQ(assembler.add_joint_state(2, kSteps + 1, Vec6::Constant(9)), Verdict::kStepOutOfRange);
  EXPECT_EQ(assembler.add_command(2, kSteps, Vec3::Zero(), Vec3::Zero()), Verdict::kStepOutOfRange)
      << "there is no command at step N";
  EXPECT_EQ(assembler.add_joint_state(2, 0, Vec6::Constant(1)), Verdict::kAccepted);
  EXPECT_EQ(assembler.add_joint_state(2, 0, Vec6::Constant(9)), Verdict::kDuplicate);
  EXPECT_EQ(assembler.record().measured[0], Vec6::Constant(1)) << "a duplicate must not overwrite";
  EXPECT_EQ(assembler.rejected(), 4u);
  EXPECT_EQ(assembler.missing(Stream::kJointState), kSteps);
}

TEST(TrialAssembler, BeginForgetsThePreviousTrial) {
  TrialAssembler assembler = make();
  for (int j = 0; j <= kSteps; ++j) {
    assembler.add_joint_state(2, static_cast<std::uint32_t>(j), Vec6::Zero());
    assembler.add_force(2, static_cast<std::uint32_t>(j), Vec3::Zero());
  }
  ASSERT_TRUE(assembler.complete());
  assembler.begin(3, std::vector<Vec6>(kSteps + 1, Vec6::Zero()), FeedforwardProfile(kSteps, Vec3::Zero()));
  EXPECT_FALSE(assembler.complete());
  EXPECT_EQ(assembler.add_joint_state(2, 0, Vec6::Zero()), Verdict::kOtherTrial);
  EXPECT_EQ(assembler.add_joint_state(3, 0, Vec6::Zero()), Verdict::kAccepted);
}

TEST(TrialAssembler, ChecksAChunkWholeWithoutAddingIt) {
  TrialAssembler assembler = make();
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 2, 0, kSteps + 1), Verdict::kAccepted);
  EXPECT_EQ(assembler.missing(Stream::kJointState), kSteps + 1) << "a check adds nothing";
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 1, 0, 1), Verdict::kOtherTrial);
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 2, 2, kSteps), Verdict::kStepOutOfRange);
  EXPECT_EQ(assembler.check_chunk(Stream::kCommand, 2, 0, kSteps + 1), Verdict::kStepOutOfRange)
      << "there is no command at step N";
  EXPECT_EQ(assembler.check_chunk(Stream::kCommand, 2, 0, kSteps), Verdict::kAccepted);
  ASSERT_EQ(assembler.add_joint_state(2, 3, Vec6::Zero()), Verdict::kAccepted);
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 2, 2, 2), Verdict::kDuplicate)
      << "one step already there refuses the whole chunk";
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 2, 0, 3), Verdict::kAccepted);
  EXPECT_EQ(assembler.rejected(), 4u);
}

TEST(TrialAssembler, AChunkIsADuplicateWhenAnyOfItsStepsIsThereTheFirstAndTheLastIncluded) {
  // The last chunk of a trial can hold one row: its first step is its only step.
  TrialAssembler assembler = make();
  ASSERT_EQ(assembler.add_joint_state(2, kSteps, Vec6::Zero()), Verdict::kAccepted);
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 2, kSteps, 1), Verdict::kDuplicate) << "the one-row last chunk";
  ASSERT_EQ(assembler.add_joint_state(2, 1, Vec6::Zero()), Verdict::kAccepted);
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 2, 1, 3), Verdict::kDuplicate) << "its first step";
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 2, 0, 2), Verdict::kDuplicate) << "its last step";
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 2, 2, 2), Verdict::kAccepted) << "steps 2, 3 are free";
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 2, 0, 1), Verdict::kAccepted) << "step 0 is free";
  EXPECT_EQ(assembler.rejected(), 3u);
  EXPECT_EQ(assembler.check_chunk(Stream::kForce, 2, kSteps, 1), Verdict::kAccepted) << "streams are apart";
}

TEST(TrialAssembler, AChunkEndingExactlyAtTheLastStepIsInRangeOnePastIsNot) {
  TrialAssembler assembler = make();
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 2, kSteps, 1), Verdict::kAccepted);
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 2, kSteps, 2), Verdict::kStepOutOfRange);
  EXPECT_EQ(assembler.check_chunk(Stream::kJointState, 2, 0xffffffffu, 2), Verdict::kStepOutOfRange)
      << "first + count must not wrap around";
  EXPECT_EQ(assembler.add_joint_state(2, kSteps, Vec6::Zero()), Verdict::kAccepted);
  EXPECT_EQ(assembler.add_joint_state(2, kSteps + 1, Vec6::Zero()), Verdict::kStepOutOfRange);
  EXPECT_EQ(assembler.add_command(2, kSteps - 1, Vec3::Zero(), Vec3::Zero()), Verdict::kAccepted);
}

}  // namespace
}  // namespace mrlc
