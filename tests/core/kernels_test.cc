// The role kernels (kernels/*.h): the plant's reset sequence and stepping, the servo law on a profile, the
// learner's trial sequence, assembly and update, and that the in-process Experiment is exactly these kernels
// composed (what the DDS plant, servo and learner run).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "mrlc/disturbance.h"
#include "mrlc/experiment.h"
#include "mrlc/kernels/force_sensor_kernel.h"
#include "mrlc/kernels/learner_kernel.h"
#include "mrlc/kernels/plant_kernel.h"
#include "mrlc/kernels/servo_kernel.h"
#include "mrlc/plant.h"
#include "mrlc/reference_trajectory.h"
#include "scenario.h"

namespace mrlc {
namespace {

constexpr int kSteps = 40;

/// `paper`: encoder quantisation, initial-state and surface non-repeatability, a fluctuation in u, so that
/// every part of the reset sequence shows in the outputs.
Config short_paper() { return testing::load_scenario("paper", {"task.steps=" + std::to_string(kSteps)}); }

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

TEST(PlantKernel, TheLockstepProtocolTakesOnlyTheStartItCanFollow) {
  Config config = short_paper();
  config.experiment.trials = 5;
  PlantKernel kernel(config);
  const auto N = static_cast<std::uint32_t>(kSteps);
  EXPECT_EQ(kernel.start(5, N), PlantRefusal::kStartBeyondTrials);
  EXPECT_EQ(kernel.start(0, N + 1), PlantRefusal::kStartOtherLength);
  EXPECT_EQ(kernel.output().trial, -1) << "a refused START changes nothing";
  ASSERT_EQ(kernel.start(1, N), PlantRefusal::kNone) << "a trial may be skipped (given up by the learner)";
  EXPECT_EQ(kernel.output().trial, 1);
  EXPECT_EQ(kernel.start(2, N), PlantRefusal::kStartDuringTrial);
  for (std::uint32_t j = 0; j < N; ++j) {
    ASSERT_EQ(kernel.command(1, j, command_at(static_cast<int>(j)), Vec3::Constant(0.5)), PlantRefusal::kNone);
    kernel.advance();
  }
  EXPECT_EQ(kernel.start(1, N), PlantRefusal::kStartNotAfterLast);
  EXPECT_EQ(kernel.start(0, N), PlantRefusal::kStartNotAfterLast);
  EXPECT_EQ(kernel.start(4, N), PlantRefusal::kNone) << "the last configured trial";
  EXPECT_EQ(kernel.held_command(), Vec3::Zero()) << "a trial starts with no command of the last one held";
  EXPECT_EQ(kernel.held_feedforward(), Vec3::Zero());
  EXPECT_STREQ(to_string(PlantRefusal::kStartNotAfterLast), "START of a trial not after the last one");
}

TEST(PlantKernel, TakesOnlyTheCommandOfTheStepItWaitsForAndHoldsItForThePeriod) {
  Config config = short_paper();
  PlantKernel kernel(config), reference(config);
  EXPECT_EQ(kernel.command(0, 0, Vec3::Ones(), Vec3::Zero()), PlantRefusal::kCommandOutOfOrder) << "no trial yet";
  ASSERT_EQ(kernel.start(2, kSteps), PlantRefusal::kNone);
  EXPECT_EQ(kernel.held_command(), Vec3::Zero()) << "a trial starts with no command held";
  EXPECT_EQ(kernel.command(1, 0, Vec3::Ones(), Vec3::Zero()), PlantRefusal::kCommandOutOfOrder) << "other trial";
  EXPECT_EQ(kernel.command(2, 1, Vec3::Ones(), Vec3::Zero()), PlantRefusal::kCommandOutOfOrder) << "a step early";
  EXPECT_EQ(kernel.held_command(), Vec3::Zero()) << "a refused command is not held";
  ASSERT_EQ(kernel.command(2, 0, command_at(0), Vec3::Constant(0.5)), PlantRefusal::kNone);
  EXPECT_EQ(kernel.held_feedforward(), Vec3::Constant(0.5));
  reference.start_trial(2);
  EXPECT_EQ(kernel.advance().true_state, reference.step(command_at(0)).true_state);
  EXPECT_EQ(kernel.command(2, 0, command_at(0), Vec3::Zero()), PlantRefusal::kCommandOutOfOrder) << "step 0 again";
  // Realtime: the command of step 1 came late; the period runs under the last one, held.
  EXPECT_EQ(kernel.advance().true_state, reference.step(command_at(0)).true_state);
  EXPECT_EQ(kernel.command(2, 1, command_at(1), Vec3::Zero()), PlantRefusal::kCommandOutOfOrder) << "too late";
  ASSERT_EQ(kernel.command(2, 2, command_at(2), Vec3::Zero()), PlantRefusal::kNone);
  EXPECT_EQ(kernel.advance().true_state, reference.step(command_at(2)).true_state);
}

/// The analytic engine whose contact force turns non-finite from its `bad_at`-th period on, with a finite state;
/// or whose fault() says so from then on.
class BrokenEngine final : public PhysicsEngine {
 public:
  BrokenEngine(const Config& c, int bad_at, bool nan_force)
      : plant_(c.plant, c.surface, c.task.control_period_s()), bad_at_(bad_at), nan_force_(nan_force) {}
  void reset(const Vec6& x0, double h) override { plant_.reset(x0, h), periods_ = 0; }
  void step(const Vec3& u, const Vec3& d) override { plant_.step(u, d), ++periods_; }
  const Vec6& state() const override { return plant_.state(); }
  Vec3 contact_force() const override {
    return nan_force_ && periods_ >= bad_at_ ? Vec3::Constant(std::numeric_limits<double>::quiet_NaN())
                                             : plant_.contact_force();
  }
  std::string fault() const override { return !nan_force_ && periods_ >= bad_at_ ? "a test fault" : ""; }
  const char* name() const override { return "broken"; }
  std::unique_ptr<PhysicsEngine> clone() const override { return std::make_unique<BrokenEngine>(*this); }

 private:
  Plant plant_;
  int bad_at_, periods_ = 0;
  bool nan_force_;
};

TEST(PlantKernel, ANonFiniteForceOfTheEngineIsNotFiniteThoughTheStateIs) {
  const Config config = testing::load_scenario("", {});
  PlantKernel kernel(config, std::make_unique<BrokenEngine>(config, 2, true));
  kernel.start_trial(0);
  kernel.step(Vec3::Zero());
  EXPECT_EQ(kernel.non_finite(), nullptr);
  kernel.step(Vec3::Zero());
  EXPECT_TRUE(kernel.output().true_state.allFinite());
  EXPECT_NE(kernel.non_finite(), nullptr) << "a NaN contact force passed the plant's check";
}

TEST(Kernels, AnEngineFaultStopsTheInProcessTrial) {
  const Config config = testing::load_scenario("", {});
  Experiment experiment(config, std::make_unique<BrokenEngine>(config, 5, false));
  TrialRecord record;
  EXPECT_THROW(experiment.run_trial(0, experiment.learning_law().initial_profile(), record), EngineFault);
}

TEST(Kernels, TheInProcessRunGoesThroughThePlantsProtocol) {
  Config config = short_paper();
  config.experiment.trials = 3;
  Experiment experiment(config);
  TrialRecord record;
  const FeedforwardProfile m(kSteps, Vec3::Zero());
  experiment.run_trial(0, m, record);
  EXPECT_THROW(experiment.run_trial(0, m, record), std::logic_error) << "START of trial 0 twice";
  EXPECT_THROW(experiment.run_trial(3, m, record), std::logic_error) << "beyond the configured trials";
  EXPECT_NO_THROW(experiment.run_trial(2, m, record));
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

// ---- The learner kernel.

/// Feeds a trial record to the kernel's assembler as the DDS learner receives it: every stream, its steps
/// in reverse order (topics are not ordered with each other), each sample twice (a reliable repeat).
void feed_reversed_twice(LearnerKernel& kernel, const TrialRecord& record) {
  TrialAssembler& a = kernel.assembler();
  const auto k = static_cast<std::uint32_t>(record.trial);
  for (int j = record.steps(); j >= 0; --j) {
    const auto s = static_cast<std::size_t>(j);
    const auto step = static_cast<std::uint32_t>(j);
    for (int repeat = 0; repeat < 2; ++repeat) {
      const auto expected = repeat == 0 ? TrialAssembler::Verdict::kAccepted : TrialAssembler::Verdict::kDuplicate;
      ASSERT_EQ(a.add_force(k, step, record.force_measured[s]), expected) << "step " << j;
      ASSERT_EQ(a.add_plant_state(k, step, record.true_state[s], record.force_true[s]), expected) << "step " << j;
      ASSERT_EQ(a.add_joint_state(k, step, record.measured[s]), expected) << "step " << j;
    }
  }
}

TEST(LearnerKernel, RunsTheTrialsInOrderAndRefusesOutOfSequenceCalls) {
  Config config = short_paper();
  config.experiment.trials = 2;
  LearnerKernel kernel(config);
  EXPECT_EQ(kernel.next_trial(), 0);
  EXPECT_EQ(kernel.profile(), kernel.learning_law().initial_profile()) << "trial 0 runs under m_0";
  EXPECT_THROW(kernel.finish_trial(), std::logic_error) << "no trial started";
  const FeedforwardProfile m0 = kernel.start_trial();
  EXPECT_TRUE(kernel.in_trial());
  EXPECT_EQ(kernel.assembler().trial(), 0);
  EXPECT_THROW(kernel.start_trial(), std::logic_error) << "trial 0 is running";
  EXPECT_THROW(kernel.finish_trial(), std::logic_error) << "no sample is in yet";
  EXPECT_EQ(kernel.missing(), 3 * (kSteps + 1));

  Experiment experiment(config);
  TrialRecord record;
  for (int k = 0; k < 2; ++k) {
    if (k > 0) kernel.start_trial();
    experiment.run_trial(k, kernel.profile(), record);
    feed_reversed_twice(kernel, record);
    EXPECT_EQ(kernel.missing(), 0);
    const LearnerOutcome outcome = kernel.finish_trial();
    EXPECT_EQ(outcome.refused.why, LearnerRefusal::Why::kNone) << outcome.refused.message();
    EXPECT_FALSE(outcome.refused);
    EXPECT_EQ(outcome.refused.message(), "");
    EXPECT_EQ(outcome.summary.trial, k);
    EXPECT_EQ(kernel.next_trial(), k + 1);
    EXPECT_EQ(outcome.next, &kernel.profile());
  }
  EXPECT_TRUE(kernel.done());
  EXPECT_THROW(kernel.start_trial(), std::logic_error) << "the run has 2 trials";
}

TEST(LearnerKernel, AssembledSamplesGiveTheInProcessLearnersResultsExactly) {
  // The DDS learner's path (samples out of order and repeated, into the kernel's assembler) and the
  // in-process path (Experiment, whose learner takes the record whole) learn the same m_k, trial after trial.
  Config config = short_paper();
  config.experiment.trials = 3;
  Experiment experiment(config);
  LearnerKernel distributed(config);
  TrialRecord record;
  for (int k = 0; k < 3; ++k) {
    experiment.run_trial(k, experiment.learner().start_trial(), record);
    const LearnerOutcome in_process = experiment.learner().finish_trial(record);
    distributed.start_trial();
    EXPECT_EQ(distributed.assembler().record().feedforward, record.feedforward) << "trial " << k << ": m_k";
    feed_reversed_twice(distributed, record);
    const LearnerOutcome assembled = distributed.finish_trial();
    EXPECT_EQ(distributed.assembler().record().impedance_error, record.impedance_error) << "trial " << k;
    EXPECT_EQ(assembled.summary.w_inf, in_process.summary.w_inf) << "trial " << k;
    EXPECT_EQ(assembled.summary.w_true_inf, in_process.summary.w_true_inf) << "trial " << k;
    EXPECT_EQ(assembled.summary.p_bar, in_process.summary.p_bar) << "trial " << k;
    ASSERT_EQ(*assembled.next, *in_process.next) << "trial " << k << ": m_" << k + 1;
  }
  EXPECT_NE(*distributed.assembler().record().feedforward.begin(), Vec3::Zero()) << "m has learned something";
}

TEST(LearnerKernel, UpdateIsEquation11OnTheMeasuredSignalsOnly) {
  const Config config = short_paper();
  Experiment experiment(config);
  TrialRecord record;
  LearnerKernel kernel(config);
  experiment.run_trial(0, kernel.start_trial(), record);
  TrialRecord changed = record;  // the true state and force differ; what the sensors saw does not
  for (auto& x : changed.true_state) x[3] += 0.01;
  for (auto& f : changed.force_true) f[0] += 5.0;
  const LearnerOutcome outcome = kernel.finish_trial(changed);

  // (48) and (11) written from the paper's pieces, independently of the kernel.
  const double dt = config.task.control_period_s();
  const ReferenceModel model = ReferenceModel::make(config.reference_model, dt);
  std::vector<Vec6> w(kSteps);
  for (std::size_t j = 0; j < w.size(); ++j)
    w[j] = impedance_error(model, record.desired[j], record.desired[j + 1], record.measured[j], record.measured[j + 1],
                           record.force_measured[j]);
  const LearningLaw law(config.learning, ScaraModel(config.plant), dt, kSteps);
  FeedforwardProfile expected;
  law.update(record.measured, w, law.initial_profile(), expected);
  EXPECT_EQ(*outcome.next, expected) << "m_1 = m_0 + L(x_hat(j)) w_hat(j): the true signals do not enter";
  EXPECT_EQ(changed.impedance_error, w);
  LearnerKernel reference(config);
  reference.start_trial();
  const LearnerOutcome truth = reference.finish_trial(record);
  EXPECT_EQ(outcome.summary.w_inf, truth.summary.w_inf);
  EXPECT_NE(outcome.summary.w_true_inf, truth.summary.w_true_inf) << "the true columns see the true state";
  EXPECT_NE(outcome.summary.f_max, truth.summary.f_max);
}

TEST(LearnerKernel, ResumesWhereTheCommittedStateSaysAndRefusesAStateOfAnotherRun) {
  Config config = short_paper();
  config.experiment.trials = 5;
  LearnerKernel kernel(config);
  FeedforwardProfile m(kSteps);
  for (int j = 0; j < kSteps; ++j) m[static_cast<std::size_t>(j)] = Vec3(0.01 * j, -0.5, 2.0);
  kernel.resume(3, m);
  EXPECT_EQ(kernel.next_trial(), 3);
  EXPECT_EQ(kernel.start_trial(), m);
  EXPECT_EQ(kernel.assembler().trial(), 3);
  EXPECT_EQ(kernel.assembler().record().feedforward, m);
  EXPECT_THROW(kernel.resume(3, m), std::logic_error) << "not in the middle of a trial";

  LearnerKernel other(config);
  EXPECT_THROW(other.resume(6, m), std::invalid_argument) << "beyond the 5 trials";
  EXPECT_THROW(other.resume(-1, m), std::invalid_argument);
  EXPECT_THROW(other.resume(2, FeedforwardProfile(kSteps + 1, Vec3::Zero())), std::invalid_argument)
      << "a profile of another task";
  EXPECT_THROW(other.resume(2, FeedforwardProfile(kSteps - 1, Vec3::Zero())), std::invalid_argument)
      << "a profile of a shorter task";
  EXPECT_THROW(other.resume(2, FeedforwardProfile{}), std::invalid_argument) << "an empty profile";
  FeedforwardProfile poisoned = m;
  poisoned[7][1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(other.resume(2, poisoned), std::invalid_argument);
  EXPECT_EQ(other.next_trial(), 0) << "a refused state changes nothing";
  other.resume(5, m);
  EXPECT_TRUE(other.done()) << "a complete run resumes to nothing";
}

TEST(LearnerKernel, ANonFiniteUpdateIsRefusedNotPassedOn) {
  Config config = short_paper();
  // A huge gain and one fast measured step: every figure of the summary stays finite, m_1 = L2 w overflows.
  config.learning.L2 = Vec3::Constant(1e305);
  Experiment experiment(config);
  LearnerKernel kernel(config);
  TrialRecord record;
  experiment.run_trial(0, kernel.start_trial(), record);
  record.measured[5][3] = 1e5;
  const LearnerOutcome outcome = kernel.finish_trial(record);
  EXPECT_EQ(outcome.refused.why, LearnerRefusal::Why::kNonFiniteUpdate) << outcome.refused.message();
  EXPECT_TRUE(outcome.refused);
  EXPECT_EQ(outcome.refused.trial, 0);
  EXPECT_EQ(outcome.refused.message(), "trial 0: the learning update produced a non-finite value (nan or inf) in m_1");
}

// The texts the learners log and stop with, for a trial other than 0: k and k + 1 in their places.
TEST(LearnerKernel, ARefusalSaysWhichTrialAndWhatWasFound) {
  using Why = LearnerRefusal::Why;
  EXPECT_EQ(LearnerRefusal({Why::kNonFiniteUpdate, 3, "an inf"}).message(),
            "trial 3: the learning update produced an inf in m_4");
  EXPECT_EQ(LearnerRefusal({Why::kNonFiniteSummary, 3, "a nan"}).message(),
            "trial 3: its summary holds a nan, computed from finite samples");
  EXPECT_FALSE(LearnerRefusal{}) << "none by default";
}

TEST(LearnerKernel, ANonFiniteSummaryFromFiniteSamplesIsRefusedNotPublished) {
  // True velocities at the edge of double (finite, so every sample check passes): the true impedance error
  // w_true of (52) overflows, the learning update (measured signals only) stays finite.
  const Config config = short_paper();
  Experiment experiment(config);
  LearnerKernel kernel(config);
  TrialRecord record;
  experiment.run_trial(0, kernel.start_trial(), record);
  record.true_state[5][3] = 1.7e308;
  record.true_state[6][3] = -1.7e308;
  const LearnerOutcome outcome = kernel.finish_trial(record);
  EXPECT_FALSE(std::isfinite(outcome.summary.w_true_inf[0])) << "the case this test is about";
  EXPECT_TRUE(outcome.summary.w_inf.allFinite());
  EXPECT_EQ(outcome.refused.why, LearnerRefusal::Why::kNonFiniteSummary) << outcome.refused.message();
  EXPECT_EQ(outcome.refused.message(),
            "trial 0: its summary holds a non-finite value (nan or inf), computed from finite samples");
}

// ---- The force-sensor kernel.

using R = ForceSensorRefusal;

TEST(ForceSensorKernel, ChunksOfAnySizeGiveTheInProcessMeasuredForces) {
  // `paper` has force noise: the measured forces are the true ones plus seeded streams, drawn in step order.
  const Config config = short_paper();
  Experiment experiment(config);
  TrialRecord record;
  experiment.run_trial(2, FeedforwardProfile(kSteps, Vec3::Zero()), record);
  ASSERT_NE(record.force_measured, record.force_true) << "the scenario must have force noise";
  ForceSensorKernel<ConfiguredForceNoise> sensor(ConfiguredForceNoise(config), kSteps);
  std::vector<Vec3> measured(kSteps + 1);
  for (int first = 0; first <= kSteps; first += 16) {  // chunks of 16 steps, the last one shorter
    const int count = std::min(16, kSteps + 1 - first);
    ASSERT_EQ(sensor.measure(2, first, &record.force_true[first], count, &measured[first]), R::kNone) << first;
  }
  EXPECT_EQ(measured, record.force_measured);
  EXPECT_EQ(sensor.next_step(), kSteps + 1);
}

TEST(ForceSensorKernel, RefusesStepsOutOfOrderAndRestartsItsStreamsAtStepZero) {
  const Config config = short_paper();
  ForceSensorKernel<ConfiguredForceNoise> sensor(ConfiguredForceNoise(config), kSteps);
  const std::vector<Vec3> f(kSteps + 1, Vec3(3.0, 0.5, -0.2));
  std::vector<Vec3> first_run(kSteps + 1), again(kSteps + 1), other(kSteps + 1);
  EXPECT_EQ(sensor.measure(0, 8, f.data(), 8, first_run.data()), R::kOutOfOrder)
      << "no trial has started: only step 0 starts one";
  ASSERT_EQ(sensor.measure(1, 0, f.data(), 8, first_run.data()), R::kNone);
  EXPECT_EQ(sensor.measure(1, 16, f.data(), 8, first_run.data() + 16), R::kOutOfOrder) << "steps 8-15 are missing";
  EXPECT_EQ(sensor.measure(2, 8, f.data(), 8, other.data()), R::kOutOfOrder) << "another trial";
  ASSERT_EQ(sensor.measure(1, 8, f.data(), kSteps - 7, first_run.data() + 8), R::kNone);
  EXPECT_EQ(sensor.measure(1, kSteps, f.data(), 2, other.data()), R::kBeyondTrial);
  EXPECT_EQ(sensor.measure(1, 0, f.data(), kSteps + 1, again.data()), R::kRepeat)
      << "the same chunk again is not measured twice";
  ASSERT_EQ(sensor.measure(2, 0, f.data(), kSteps + 1, other.data()), R::kNone);
  EXPECT_NE(other, first_run) << "each trial has streams of its own";
  EXPECT_TRUE(sensor.integrity_error().empty());
  // A sensor made afresh (a resumed run) measuring trial 1 again draws trial 1's streams again.
  ForceSensorKernel<ConfiguredForceNoise> fresh(ConfiguredForceNoise(config), kSteps);
  ASSERT_EQ(fresh.measure(1, 0, f.data(), kSteps + 1, again.data()), R::kNone);
  EXPECT_EQ(again, first_run) << "the streams restart with the trial";
}

// The texts the DDS sensor counts refusals under (metadata.yaml, the e2e tests grep them): unchanged.
TEST(ForceSensorKernel, EachRefusalHasItsText) {
  EXPECT_STREQ(to_string(R::kNone), "accepted");
  EXPECT_STREQ(to_string(R::kBeyondTrial), "steps beyond the trial");
  EXPECT_STREQ(to_string(R::kRepeat), "a repeat of steps already measured");
  EXPECT_STREQ(to_string(R::kOutOfOrder), "plant trace chunk out of order");
  EXPECT_STREQ(to_string(R::kIntegrityError), "integrity error");
}

// A second writer of plant_trace (a forged identity with the run's token): steps measured already coming again
// with other forces, or a trial beginning while another is under way, are an integrity error; nothing more is
// measured. Before, a step-0 chunk of another trial restarted the sensor's trial and the run stalled.
TEST(ForceSensorKernel, ASecondWriterOfThePlantTraceIsAnIntegrityError) {
  const Config config = short_paper();
  using Kernel = ForceSensorKernel<ConfiguredForceNoise>;
  const std::vector<Vec3> f(kSteps + 1, Vec3(3.0, 0.5, -0.2)), forged(kSteps + 1, Vec3(1e-3, 1e-3, 1e-3));
  std::vector<Vec3> out(kSteps + 1);
  {
    Kernel sensor(ConfiguredForceNoise(config), kSteps);
    ASSERT_EQ(sensor.measure(0, 0, f.data(), 16, out.data()), R::kNone);
    EXPECT_EQ(sensor.measure(0, 0, forged.data(), 16, out.data()), R::kIntegrityError);
    EXPECT_EQ(sensor.integrity_error(), "trial 0, step 0: a true force other than the one already measured");
    EXPECT_EQ(sensor.measure(0, 16, f.data(), 16, out.data()), R::kIntegrityError) << "nothing more";
  }
  {
    Kernel sensor(ConfiguredForceNoise(config), kSteps);
    ASSERT_EQ(sensor.measure(0, 0, f.data(), 16, out.data()), R::kNone);
    EXPECT_EQ(sensor.measure(25, 0, forged.data(), 16, out.data()), R::kIntegrityError);
    EXPECT_EQ(sensor.integrity_error(), "trial 25 begins while trial 0 is at step 16");
  }
  {
    // The forged chunk first: the run's own trial then begins while the forged one is under way.
    Kernel sensor(ConfiguredForceNoise(config), kSteps);
    ASSERT_EQ(sensor.measure(25, 0, forged.data(), 16, out.data()), R::kNone);
    EXPECT_EQ(sensor.measure(0, 0, f.data(), 16, out.data()), R::kIntegrityError);
    EXPECT_EQ(sensor.integrity_error(), "trial 0 begins while trial 25 is at step 16");
  }
  {
    // After a whole trial the next may be any (a run resumed elsewhere is a new sensor; trials need not be k + 1).
    Kernel sensor(ConfiguredForceNoise(config), kSteps);
    ASSERT_EQ(sensor.measure(3, 0, f.data(), kSteps + 1, out.data()), R::kNone);
    EXPECT_EQ(sensor.measure(7, 0, f.data(), 16, out.data()), R::kNone);
    EXPECT_TRUE(sensor.integrity_error().empty());
  }
}

}  // namespace
}  // namespace mrlc
