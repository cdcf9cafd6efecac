// The paper's experiment in one process: what the scenarios must show.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "mrlc/experiment.h"
#include "scenario.h"

namespace mrlc {
namespace {

/// Runs K trials, keeping every summary, and optionally the record of the last one.
std::vector<TrialSummary> run(Config config, int trials, TrialRecord* last = nullptr) {
  config.experiment.trials = trials;  // the plant starts no trial beyond the run's
  Experiment experiment(config);
  FeedforwardProfile m = experiment.learning_law().initial_profile(), next;
  TrialRecord record;
  std::vector<TrialSummary> summaries;
  for (int k = 0; k < trials; ++k) {
    experiment.run_trial(k, m, record);
    summaries.push_back(experiment.summarise(record));
    experiment.learn(record, m, next);
    m.swap(next);
  }
  if (last) *last = record;
  return summaries;
}

/// Median over the last n trials of a per-trial figure: the bound the error settles at.
double settled(const std::vector<TrialSummary>& s, int joint, int n, bool true_error = true) {
  std::vector<double> v;
  for (std::size_t k = s.size() - static_cast<std::size_t>(n); k < s.size(); ++k)
    v.push_back(true_error ? s[k].w_true_inf[joint] : s[k].w_inf[joint]);
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(Experiment, IdealConvergesThroughFreeMotionContactAndTransitions) {
  const std::vector<TrialSummary> s = run(testing::load_scenario("ideal"), 50);
  const TrialSummary& first = s.front();
  const TrialSummary& last = s.back();
  EXPECT_GT(first.w_inf[1] / last.w_inf[1], 1000.0) << "joint 2 (free motion)";
  EXPECT_GT(first.w_inf[2] / last.w_inf[2], 1000.0) << "joint 3 (free motion)";
  EXPECT_GT(first.w_inf[0] / last.w_inf[0], 100.0) << "joint 1 (contact)";
  // The trial goes free -> contact -> free: contact begins after the start and ends before the end.
  EXPECT_GT(last.contact_first_step, 0);
  EXPECT_LT(last.contact_last_step, 719);
  EXPECT_GT(last.contact_last_step, last.contact_first_step);
  // The onset moves from trial to trial (Remark 3: one law, no switching, wherever the contact falls).
  std::set<int> onsets;
  for (const TrialSummary& t : s) onsets.insert(t.contact_first_step);
  EXPECT_GE(onsets.size(), 3u);
}

TEST(Experiment, AtRestInContactTheForceIsTheTargetImpedance) {
  // Once learned, the contact joint obeys (45): near the bottom of the dip, where theta_d is at rest,
  // f1 = K_m (z - z_d) > 0 with the robot above the commanded point.
  const Config config = testing::load_scenario("ideal");
  TrialRecord record;
  run(config, 50, &record);
  const int bottom = config.task.z1_segment_samples / config.task.control_period_samples;  // z_d minimum
  const auto j = static_cast<std::size_t>(bottom);
  const double z = record.true_state[j][0], z_d = record.desired[j][0], f1 = record.force_true[j][0];
  ASSERT_GT(f1, 1.0);
  EXPECT_GT(z, z_d);
  // Not exactly at rest: the impedance's own transient (M_m, C_m terms) remains, a few percent.
  constexpr double kNotQuiteStatic = 0.05;
  EXPECT_NEAR(f1, config.reference_model.stiffness_Km[0] * (z - z_d), kNotQuiteStatic * f1);
}

TEST(Experiment, SameSeedSameRunBitForBit) {
  const Config config = testing::load_scenario("paper");
  TrialRecord a, b;
  const auto sa = run(config, 3, &a);
  const auto sb = run(config, 3, &b);
  for (std::size_t j = 0; j < a.measured.size(); ++j) {
    ASSERT_EQ(a.measured[j], b.measured[j]) << "step " << j;
    ASSERT_EQ(a.force_measured[j], b.force_measured[j]) << "step " << j;
  }
  EXPECT_EQ(sa.back().w_inf, sb.back().w_inf);
  Config other = config;
  other.experiment.seed = 2;
  TrialRecord c;
  run(other, 3, &c);
  EXPECT_NE(a.force_measured[10], c.force_measured[10]);
}

TEST(Experiment, PaperScenarioFallsAndSettlesAtABound) {
  const std::vector<TrialSummary> s = run(testing::load_scenario("paper"), 60);
  for (int i = 0; i < 3; ++i) {
    const double start = s.front().w_true_inf[i];
    const double early = settled({s.begin() + 20, s.begin() + 40}, i, 20);
    const double late = settled(s, i, 20);
    EXPECT_LT(late, start / 1.5) << "joint " << i + 1 << " falls";
    EXPECT_LT(std::abs(late - early), 0.5 * late) << "joint " << i + 1 << " settles";
    EXPECT_GT(late, 0.0) << "joint " << i + 1 << ": a bound, not zero, with noise";
  }
}

TEST(Experiment, DoublingTheForceNoiseDoublesTheFinalBound) {
  // (17): the bound grows linearly with eps_n. Force noise is the only disturbance here, so the ratio is 2.
  auto bound = [](double noise_N) {
    const auto s = run(
        testing::load_scenario("ideal", {"force_noise=[{model: uniform, bound_N: " + std::to_string(noise_N) + "}]"}),
        60);
    return settled(s, 1, 20);
  };
  const double b1 = bound(0.1), b2 = bound(0.2), b4 = bound(0.4);
  constexpr double kRoughly = 0.25;  // sup-norms of random sequences: the ratio is 2 within sampling spread
  EXPECT_NEAR(b2 / b1, 2.0, 2.0 * kRoughly);
  EXPECT_NEAR(b4 / b2, 2.0, 2.0 * kRoughly);
}

TEST(Experiment, ForgettingFactorRaisesTheBound) {
  // Remark 1: psi > 0 adds psi ||m_e - m_0|| to the bound (17).
  const std::string noise = "force_noise=[{model: uniform, bound_N: 0.1}]";
  const auto plain = run(testing::load_scenario("ideal", {noise}), 60);
  const auto forgetting = run(testing::load_scenario("ideal", {noise, "learning.forgetting_factor_psi=0.05"}), 60);
  for (int i = 0; i < 3; ++i) EXPECT_GT(settled(forgetting, i, 20), 2.0 * settled(plain, i, 20)) << "joint " << i + 1;
}

TEST(Baselines, PdOnlyRepeatsTrialZero) {
  const auto s = run(testing::load_baseline("ideal", "pd-only"), 4);
  for (const TrialSummary& t : s) {
    EXPECT_EQ(t.w_inf, s.front().w_inf) << "trial " << t.trial;
    EXPECT_EQ(t.contact_first_step, s.front().contact_first_step) << "trial " << t.trial;
  }
}

TEST(Baselines, TrajectoryIlcTracksInFreeMotionButMissesTheImpedanceInContact) {
  constexpr int kTrials = 40;
  const auto mrlc = run(testing::load_scenario("ideal"), kTrials);
  const auto ilc = run(testing::load_baseline("ideal", "trajectory-ilc"), kTrials);
  // Free motion (joints 2, 3): the conventional ILC learns the trajectory too.
  EXPECT_GT(ilc.front().e_inf[1] / ilc.back().e_inf[1], 1000.0) << "joint 2";
  EXPECT_GT(ilc.front().e_inf[2] / ilc.back().e_inf[2], 1000.0) << "joint 3";
  // Contact (joint 1): it reaches theta_d by pressing into the surface, so the impedance error does not
  // fall and the force overshoots what the target impedance asks, which MRLC learns.
  EXPECT_GT(ilc.back().w_inf[0], ilc.front().w_inf[0]) << "impedance error of joint 1 rises";
  EXPECT_GT(mrlc.front().w_inf[0] / mrlc.back().w_inf[0], 30.0) << "MRLC: joint 1 falls";
  constexpr double kForceOvershoot = 2.0;  // measured: about 18 N against 6 N
  EXPECT_GT(ilc.back().f_max, kForceOvershoot * mrlc.back().f_max);
}

TEST(Baselines, LearnDispatchesOnTheConfiguredError) {
  // The trajectory law is (11) applied to x_d(j+1) - x_hat(j+1): check against the law called directly.
  const Config config = testing::load_baseline("ideal", "trajectory-ilc");
  Experiment experiment(config);
  const FeedforwardProfile m = experiment.learning_law().initial_profile();
  TrialRecord record;
  experiment.run_trial(0, m, record);
  std::vector<Vec6> tracking(record.impedance_error.size());
  for (std::size_t j = 0; j < tracking.size(); ++j) tracking[j] = record.desired[j + 1] - record.measured[j + 1];
  FeedforwardProfile expected, actual;
  experiment.learning_law().update(record.measured, tracking, m, expected);
  experiment.learn(record, m, actual);
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t j = 0; j < actual.size(); ++j) ASSERT_EQ(actual[j], expected[j]) << "step " << j;
}

}  // namespace
}  // namespace mrlc
