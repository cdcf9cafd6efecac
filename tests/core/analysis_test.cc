// The convergence analysis: condition (16) and the lifted trial-to-trial map.
#include <gtest/gtest.h>

#include <algorithm>

#include "mrlc/analysis.h"
#include "scenario.h"

namespace mrlc {
namespace {

TEST(ConvergenceAnalysis, DefaultIsPredictedToConverge) {
  const ConvergenceAnalysis analysis = check_before_trials(testing::load_scenario(""));
  EXPECT_TRUE(analysis.converges) << analysis.verdict;
  EXPECT_LT(analysis.lifted_spectral_radius, 1.0);
  EXPECT_LE(analysis.peak_growth, 10.0);
  EXPECT_EQ(analysis.lifted_dimension, 3 * 720);
}

TEST(ConvergenceAnalysis, StiffSurfaceIsFlaggedThoughCondition16Holds) {
  const Config stiff = testing::load_scenario("stiff-surface");
  const ConvergenceAnalysis analysis = check_before_trials(stiff);
  EXPECT_LT(analysis.p_bar, 1.0) << "the paper's condition does not see the surface";
  EXPECT_FALSE(analysis.converges);
  EXPECT_NE(analysis.verdict.find("transient growth"), std::string::npos) << analysis.verdict;
  EXPECT_GT(analysis.lifted_inf_norm, check_before_trials(testing::load_scenario("")).lifted_inf_norm);
}

TEST(ConvergenceAnalysis, TrajectoryIlcBaselineIsPredictedToConverge) {
  // Its gain reads all six rows (L1 != 0): the 3 rows m(j) cannot move in one step must not count as
  // an eigenvalue 1 of the learning map.
  const ConvergenceAnalysis analysis = check_before_trials(testing::load_baseline("ideal", "trajectory-ilc"));
  EXPECT_EQ(analysis.lifted_dimension, 6 * 720);
  EXPECT_LT(analysis.lifted_spectral_radius, 1.0);
  EXPECT_TRUE(analysis.converges) << analysis.verdict;
}

TEST(ConvergenceAnalysis, TrajectoryIlcWithMrlcGainsIsFlagged) {
  // MRLC's L2 on the tracking error instead of (48): the same p_bar (same first Markov parameter), but
  // without G_m's differencing the lifted map grows enormously; runs confirm it.
  const ConvergenceAnalysis mrlc = check_before_trials(testing::load_scenario("ideal"));
  const ConvergenceAnalysis trajectory =
      check_before_trials(testing::load_scenario("ideal", {"learning.law=trajectory"}));
  EXPECT_DOUBLE_EQ(trajectory.p_bar, mrlc.p_bar);
  EXPECT_FALSE(trajectory.converges);
  EXPECT_NE(trajectory.verdict.find("transient growth"), std::string::npos) << trajectory.verdict;
}

TEST(ConvergenceAnalysis, NoLearningIsNotConvergence) {
  const ConvergenceAnalysis analysis = check_before_trials(testing::load_baseline("ideal", "pd-only"));
  EXPECT_FALSE(analysis.converges);
  EXPECT_NE(analysis.verdict.find("no learning"), std::string::npos) << analysis.verdict;
}

TEST(ConvergenceAnalysis, StiffSurfaceReallyDiverges) {
  // The prediction is not an artefact: run it, and the contact joint's error grows trial after trial.
  Config stiff = testing::load_scenario("stiff-surface");
  Experiment experiment(stiff);
  FeedforwardProfile m = experiment.learning_law().initial_profile(), next;
  TrialRecord record;
  std::vector<double> w1;
  for (int k = 0; k < 12; ++k) {
    experiment.run_trial(k, m, record);
    w1.push_back(experiment.summarise(record).w_inf[0]);
    experiment.learn(record, m, next);
    m.swap(next);
  }
  EXPECT_GT(w1.back(), 3.0 * w1.front());
}

TEST(ConvergenceAnalysis, LiftedPredictionTracksTheActualRun) {
  // The linearised map predicts the sup-norm of the real (nonlinear) run's error within a factor.
  const Config config = testing::load_scenario("ideal");
  Experiment experiment(nominal(config));
  FeedforwardProfile m = experiment.learning_law().initial_profile(), next;
  TrialRecord record;
  experiment.run_trial(0, m, record);
  AnalysisConfig horizon = config.analysis;
  horizon.horizon_trials = 10;
  const ConvergenceAnalysis analysis = analyse_convergence(experiment, record, horizon);
  std::vector<Vec3> actual;
  for (int k = 0; k <= 10; ++k) {
    if (k > 0) experiment.run_trial(k, m, record);
    actual.push_back(experiment.summarise(record).w_inf);
    experiment.learn(record, m, next);
    m.swap(next);
  }
  constexpr double kLinearisationFactor = 3.0;  // nonlinear contact onset moves; the linear map cannot know
  for (int k : {1, 5, 10})
    for (int i = 0; i < 3; ++i) {
      const double predicted = analysis.predicted_sup[static_cast<std::size_t>(k)][i];
      const double observed = actual[static_cast<std::size_t>(k)][i];
      EXPECT_LT(predicted, kLinearisationFactor * observed) << "trial " << k << ", joint " << i + 1;
      EXPECT_GT(predicted, observed / kLinearisationFactor) << "trial " << k << ", joint " << i + 1;
    }
}

}  // namespace
}  // namespace mrlc
