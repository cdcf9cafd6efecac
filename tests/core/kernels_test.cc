// The role kernels (kernels/*.h): the plant's reset sequence and stepping, the servo law on a profile, and
// that Experiment::run_trial is exactly these kernels composed (what the DDS plant and servo run).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "mrlc/disturbance.h"
#include "mrlc/experiment.h"
#include "mrlc/kernels/plant_kernel.h"
#include "mrlc/kernels/servo_kernel.h"
#include "mrlc/reference_trajectory.h"
#include "scenario.h"

namespace mrlc {
namespace {

constexpr int kSteps = 40;

/// `paper`: encoder quantisation, initial-state and surface non-repeatability, a fluctuation in u, so that
/// every part of the reset sequence shows in the outputs.
Config short_paper() {
  return testing::load_scenario("paper", {"task.steps=" + std::to_string(kSteps)});
}

/// A command that differs per step and per joint.
Vec3 command_at(int j) { return Vec3(20.0 + 0.5 * j, -3.0 + 0.1 * j, 1.0 - 0.05 * j); }

TEST(PlantKernel, StartTrialIsTheResetSequenceOfTrialK) {
  const Config config = short_paper();
  PlantKernel kernel(config);
  const Vec6 x0 = ReferenceTrajectory(config.task).at_step(0).state();
  for (int k : {0, 3, 7}) {
    const TrialConditions conditions = draw_trial_conditions(config, x0, k);
    const PlantOutput& out = kernel.start_trial(k);
    EXPECT_EQ(out.trial, k);
    EXPECT_EQ(out.step, 0);
    EXPECT_EQ(out.true_state, conditions.initial_state) << "x_k(0) = x^0 + sigma_k (7)";
    EXPECT_EQ(kernel.surface_height(), conditions.surface_height);
  }
  EXPECT_NE(draw_trial_conditions(config, x0, 3).initial_state, draw_trial_conditions(config, x0, 7).initial_state)
      << "the scenario must make trials differ, or this test sees nothing";
}

TEST(PlantKernel, ATrialStartedAgainRepeatsItselfExactly) {
  // The encoders (backward-difference velocity, quantisation) and the fluctuation stream restart with the
  // trial: trial 2 after trial 5 is trial 2 run first.
  const Config config = short_paper();
  PlantKernel fresh(config), reused(config);
  reused.start_trial(5);
  for (int j = 0; j < 10; ++j) reused.step(command_at(j));
  fresh.start_trial(2);
  reused.start_trial(2);
  for (int j = 0; j < kSteps; ++j) {
    const PlantOutput& a = fresh.step(command_at(j));
    const PlantOutput& b = reused.step(command_at(j));
    ASSERT_EQ(a.measured, b.measured) << "step " << j + 1;
    ASSERT_EQ(a.true_state, b.true_state) << "step " << j + 1;
    ASSERT_EQ(a.force_true, b.force_true) << "step " << j + 1;
  }
  EXPECT_TRUE(fresh.between_trials());
}

TEST(PlantKernel, StepsOnlyInsideATrial) {
  PlantKernel kernel(short_paper());
  EXPECT_TRUE(kernel.between_trials());
  EXPECT_THROW(kernel.step(Vec3::Zero()), std::logic_error) << "no START yet";
  kernel.start_trial(0);
  for (int j = 0; j < kSteps; ++j) EXPECT_EQ(kernel.step(command_at(j)).step, j + 1);
  EXPECT_THROW(kernel.step(Vec3::Zero()), std::logic_error) << "step N reached: no command at N";
  EXPECT_EQ(kernel.non_finite(), nullptr);
}

TEST(PlantKernel, AMeasuredStateIsTheEncodersViewOfTheTrueOne) {
  const Config config = short_paper();
  PlantKernel kernel(config);
  kernel.start_trial(1);
  const PlantOutput& out = kernel.step(command_at(0));
  EXPECT_NE(out.measured, out.true_state) << "quantised encoders and a backward-difference velocity";
  EXPECT_LE((position(out.measured) - position(out.true_state)).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(ServoKernel, IsTheServoLawOnTheProfileOfItsTrial) {
  const Config config = short_paper();
  ServoKernel kernel(config);
  EXPECT_EQ(kernel.profile_trial(), -1);
  FeedforwardProfile m;
  for (int j = 0; j < kSteps; ++j) m.emplace_back(0.1 * j, -0.2 * j, 0.3 * j);
  FeedforwardProfile given = m;
  kernel.take_profile(4, given);
  EXPECT_EQ(kernel.profile_trial(), 4);
  const ServoLaw law(config.servo);
  const Vec6 measured = kernel.desired()[7] + (Vec6() << 1e-3, -2e-3, 3e-3, 0.01, -0.02, 0.03).finished();
  const ServoOutput out = kernel.command(7, measured);
  EXPECT_EQ(out.feedforward, m[7]);
  EXPECT_EQ(out.command, law.command(kernel.desired()[7], measured, m[7])) << "(44) with m_k(j)";
  EXPECT_NE(out.command, law.command(kernel.desired()[7], measured, m[8])) << "a step off would show";
  EXPECT_THROW(kernel.command(kSteps, measured), std::out_of_range) << "no command at N";
  FeedforwardProfile short_profile(kSteps - 1, Vec3::Zero());
  EXPECT_THROW(kernel.take_profile(5, short_profile), std::invalid_argument);
  EXPECT_EQ(kernel.profile_trial(), 4) << "a refused profile changes nothing";
}

TEST(Kernels, ExperimentRunTrialIsThePlantAndServoKernelsComposed) {
  const Config config = short_paper();
  Experiment experiment(config);
  FeedforwardProfile m;
  for (int j = 0; j < kSteps; ++j) m.emplace_back(0.5 * std::sin(0.1 * j), 0.01 * j, -0.02 * j);
  TrialRecord record;
  experiment.run_trial(3, m, record);

  PlantKernel plant(config);
  ServoKernel servo(config);
  servo.set_profile(3, m);
  const PlantOutput* out = &plant.start_trial(3);
  EXPECT_EQ(record.surface_height, plant.surface_height());
  for (int j = 0; j <= kSteps; ++j) {
    const auto s = static_cast<std::size_t>(j);
    ASSERT_EQ(record.measured[s], out->measured) << "step " << j;
    ASSERT_EQ(record.true_state[s], out->true_state) << "step " << j;
    ASSERT_EQ(record.force_true[s], out->force_true) << "step " << j;
    if (j == kSteps) break;
    const ServoOutput u = servo.command(j, out->measured);
    ASSERT_EQ(record.command[s], u.command) << "step " << j;
    ASSERT_EQ(record.feedforward[s], u.feedforward) << "step " << j;
    out = &plant.step(u.command);
  }
}

}  // namespace
}  // namespace mrlc
