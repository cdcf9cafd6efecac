// The model-based law: the Riccati solve against a dense solve, the analytic Jacobians against finite
// differences, the contact fit, and convergence on the stiff surface where the paper's law diverges.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdio>
#include <random>

#include "mrlc/analysis.h"
#include "mrlc/experiment.h"
#include "mrlc/learner_model.h"
#include "mrlc/lifted_system.h"
#include "mrlc/model_based_law.h"
#include "mrlc/plant.h"
#include "scenario.h"

namespace mrlc {
namespace {

/// A small random lifted system whose A_j are contractions-ish, so P is well scaled.
LiftedSystem random_system(int steps, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto fill = [&](auto& m) {
    for (int r = 0; r < m.rows(); ++r)
      for (int c = 0; c < m.cols(); ++c) m(r, c) = u(rng);
  };
  LiftedSystem system;
  system.resize(steps);
  for (int j = 0; j < steps; ++j) {
    const auto s = static_cast<std::size_t>(j);
    fill(system.A[s]);
    system.A[s] *= 0.3;
    fill(system.B[s]);
    fill(system.C[s]);
    fill(system.D[s]);
    system.D[s] += 2.0 * Mat3::Identity();
  }
  return system;
}

Eigen::VectorXd stacked(const Profile& p) {
  Eigen::VectorXd v(kJoints * static_cast<int>(p.size()));
  for (std::size_t j = 0; j < p.size(); ++j) v.segment<kJoints>(kJoints * static_cast<int>(j)) = p[j];
  return v;
}

Profile random_profile(int steps, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Profile p(static_cast<std::size_t>(steps));
  for (Vec3& v : p) v = Vec3(u(rng), u(rng), u(rng));
  return p;
}

TEST(LiftedSystem, ApplyAndTransposeEqualTheDenseMatrix) {
  const LiftedSystem system = random_system(9, 1);
  const Eigen::MatrixXd P = system.dense();
  const Profile v = random_profile(9, 2);
  EXPECT_LT((stacked(system.apply(v)) - P * stacked(v)).norm(), 1e-12 * (P * stacked(v)).norm());
  EXPECT_LT((stacked(system.apply_transpose(v)) - P.transpose() * stacked(v)).norm(),
            1e-12 * (P.transpose() * stacked(v)).norm());
  // Causal: block lower-triangular, D_j on the diagonal.
  EXPECT_EQ(P.topRightCorner(3, 3 * 8).norm(), 0.0);
  EXPECT_EQ((P.block<3, 3>(3 * 4, 3 * 4) - system.D[4]).norm(), 0.0);
}

TEST(LiftedSystem, RiccatiSolveEqualsTheDenseNormalEquations) {
  // argmin |e + P u|_Q^2 + |u + g|_R^2 is u = -(P'QP + R)^-1 (P'Q e + R g): the O(N n^3) recursion and the
  // dense solve of the 3N x 3N normal equations must agree.
  constexpr int kSteps = 12;
  const LiftedSystem system = random_system(kSteps, 3);
  const Profile e = random_profile(kSteps, 4), g = random_profile(kSteps, 5);
  const Mat3 Q = Vec3(4.0, 1.0, 0.25).asDiagonal();
  for (const double lambda : {1e-6, 1e-2, 1.0, 100.0}) {
    const Mat3 R = lambda * Mat3::Identity();
    Profile u;
    ASSERT_TRUE(solve_norm_optimal(system, Q, R, e, g, u));
    const Eigen::MatrixXd P = system.dense();
    Eigen::MatrixXd QQ = Eigen::MatrixXd::Zero(3 * kSteps, 3 * kSteps), RR = QQ;
    for (int j = 0; j < kSteps; ++j) {
      QQ.block<3, 3>(3 * j, 3 * j) = Q;
      RR.block<3, 3>(3 * j, 3 * j) = R;
    }
    const Eigen::VectorXd dense =
        (P.transpose() * QQ * P + RR).ldlt().solve(-(P.transpose() * QQ * stacked(e) + RR * stacked(g)));
    EXPECT_LT((stacked(u) - dense).norm(), 1e-9 * dense.norm()) << "lambda " << lambda;
  }
}

TEST(LiftedSystem, GainSquaredIsTheLargestSingularValueSquared) {
  const LiftedSystem system = random_system(10, 6);
  const Mat3 Q = Vec3(2.0, 1.0, 3.0).asDiagonal();
  Eigen::MatrixXd QQ = Eigen::MatrixXd::Zero(30, 30);
  for (int j = 0; j < 10; ++j) QQ.block<3, 3>(3 * j, 3 * j) = Q;
  const Eigen::MatrixXd M = system.dense().transpose() * QQ * system.dense();
  const double largest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().maxCoeff();
  EXPECT_NEAR(lifted_gain_squared(system, Q, 300), largest, 1e-6 * largest);
}

/// The stiff surface's plant and a contact state: 1 mm into the surface, moving down.
struct StiffSetting {
  Config config = testing::load_scenario("stiff-surface", {"learning.law=model_based"});
  ContactBelief contact;
  StiffSetting() {
    contact.surface = config.surface;
    contact.height_m = config.surface.height_m;
  }
};

TEST(LearnerModel, ValueIsThePlantsOwnArithmetic) {
  // With the plant's parameters and substeps the model's one-period map is Plant::advance, bit for bit.
  const StiffSetting s;
  const Plant plant(s.config.plant, s.config.surface, s.config.task.control_period_s());
  const LearnerModel model(s.config.plant, s.config.servo, s.config.task.control_period_s(), s.config.plant.substeps);
  const Vec6 x = stack(Vec3(s.contact.height_m - 1e-3, 2.2, 1.6), Vec3(-0.02, 0.3, -0.2));
  const Vec3 u(20.0, 1.0, -0.5);
  EXPECT_EQ(model.advance(x, u, s.contact), plant.advance(x, u, s.contact.height_m));
  Mat6 dx;
  Mat63 du;
  EXPECT_EQ(model.advance(x, u, s.contact, &dx, &du), plant.advance(x, u, s.contact.height_m));
}

TEST(LearnerModel, JacobiansEqualFiniteDifferences) {
  // Free motion, contact with the stiff surface, and the elbow beyond its end stop: the analytic
  // sensitivities carried through RK4 against central differences of the model's own map.
  const StiffSetting s;
  const LearnerModel model(s.config.plant, s.config.servo, s.config.task.control_period_s(), 3);
  const Vec6 desired = stack(Vec3(s.contact.height_m - 5e-3, 2.3, 1.5), Vec3(-0.01, 0.2, -0.1));
  const Vec3 m(2.0, 0.5, -0.3);
  const std::vector<Vec6> states = {
      stack(Vec3(-0.010, 2.1, 1.8), Vec3(-0.013, 0.4, -0.3)),                                // free
      stack(Vec3(s.contact.height_m - 4e-4, 2.4, 1.3), Vec3(-0.01, 0.1, 0.2)),               // in contact
      stack(Vec3(-0.010, 2.1, s.config.plant.joint_upper[2] + 1e-3), Vec3(0.0, 0.2, 0.05)),  // in the end stop
  };
  for (std::size_t c = 0; c < states.size(); ++c) {
    const Vec6& x = states[c];
    Mat6 A;
    Mat63 B;
    model.step(x, desired, m, s.contact, &A, &B);
    Mat6 A_fd;
    Mat63 B_fd;
    for (int i = 0; i < kState; ++i) {
      const double h = i < kJoints ? 1e-7 : 1e-6;
      Vec6 plus = x, minus = x;
      plus[i] += h;
      minus[i] -= h;
      A_fd.col(i) = (model.step(plus, desired, m, s.contact) - model.step(minus, desired, m, s.contact)) / (2 * h);
    }
    for (int i = 0; i < kJoints; ++i) {
      Vec3 plus = m, minus = m;
      plus[i] += 1e-4;
      minus[i] -= 1e-4;
      B_fd.col(i) = (model.step(x, desired, plus, s.contact) - model.step(x, desired, minus, s.contact)) / 2e-4;
    }
    EXPECT_LT((A - A_fd).norm(), 1e-5 * A.norm()) << "case " << c << "\n" << A << "\n\n" << A_fd;
    EXPECT_LT((B - B_fd).norm(), 1e-6 * B.norm()) << "case " << c;
    Mat36 F;
    model.force(x, s.contact, &F);
    Vec6 plus = x, minus = x;
    plus[0] += 1e-9;
    minus[0] -= 1e-9;
    const double df_dz = (model.force(plus, s.contact) - model.force(minus, s.contact))[0] / 2e-9;
    EXPECT_NEAR(F(0, 0), df_dz, 1e-5 * std::abs(df_dz) + 1e-9) << "case " << c;
  }
}

TEST(LearnerModel, ContactFitRecoversHeightAndStiffnessFromOneTrial) {
  // The fit needs nothing but the measured force and position: a configured stiffness 10x wrong is ignored.
  Config config = testing::load_scenario("stiff-surface");
  Experiment experiment(config);
  TrialRecord record;
  experiment.run_trial(0, experiment.learning_law().initial_profile(), record);
  ContactBelief wrong;
  wrong.surface = config.surface;
  wrong.surface.stiffness *= 10.0;
  wrong.height_m = config.surface.height_m + 5e-3;
  const ContactBelief fitted = fit_contact(record.measured, record.force_measured, wrong);
  ASSERT_TRUE(fitted.fitted);
  EXPECT_GT(fitted.samples, 50);
  EXPECT_NEAR(fitted.surface.stiffness / config.surface.stiffness, 1.0, 1e-6);
  EXPECT_NEAR(fitted.height_m, config.surface.height_m, 1e-9);
  // No contact in the trial: the belief stays as given.
  const ContactBelief none =
      fit_contact(record.measured, std::vector<Vec3>(record.measured.size(), Vec3::Zero()), wrong);
  EXPECT_FALSE(none.fitted);
  EXPECT_EQ(none.surface.stiffness, wrong.surface.stiffness);
}

TEST(ModelBasedLaw, UpdateIsAPureFunctionOfTheRecord) {
  // The learner process and the in-process runner call the same update on the same record: it must depend
  // on nothing else, so the two runs stay equal byte for byte.
  const Config config = testing::load_scenario("ideal", {"learning.law=model_based"});
  Experiment experiment(config);
  TrialRecord record;
  const FeedforwardProfile m0 = experiment.learning_law().initial_profile();
  experiment.run_trial(0, m0, record);
  FeedforwardProfile a, b;
  experiment.learn(record, m0, a);
  Experiment other(config);
  other.learn(record, m0, b);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, m0);
  ModelBasedLaw::Report report;
  FeedforwardProfile c;
  ASSERT_TRUE(ModelBasedLaw(config).update(record, m0, c, &report));
  EXPECT_EQ(a, c);
  EXPECT_TRUE(report.contact.fitted);
  EXPECT_LT(report.error_cost_after, 1e-3 * report.cost_before);  // the model's prediction of the next trial
}

TEST(ModelBasedLaw, TheStepBetaMovesThatFractionOfTheWayToTheOptimum) {
  // m_{k+1} = m_k + beta (m_opt - m_k): with beta = 1 the update is m_opt itself.
  const Config full = testing::load_scenario("ideal", {"learning.law=model_based", "learning.model_based.step=1"});
  Experiment experiment(full);
  TrialRecord record;
  const FeedforwardProfile m0 = experiment.learning_law().initial_profile();
  experiment.run_trial(0, m0, record);
  FeedforwardProfile optimum;
  ASSERT_TRUE(ModelBasedLaw(full).update(record, m0, optimum));
  ASSERT_NE(optimum, m0);
  for (const double beta : {0.25, 0.5, 1.5}) {
    SCOPED_TRACE("beta " + std::to_string(beta));
    const Config config = testing::load_scenario(
        "ideal", {"learning.law=model_based", "learning.model_based.step=" + std::to_string(beta)});
    FeedforwardProfile next;
    ASSERT_TRUE(ModelBasedLaw(config).update(record, m0, next));
    ASSERT_EQ(next.size(), optimum.size());
    double largest = 0.0;
    for (std::size_t j = 0; j < next.size(); ++j) {
      const Vec3 expected = m0[j] + beta * (optimum[j] - m0[j]);
      largest = std::max(largest, (next[j] - expected).cwiseAbs().maxCoeff());
    }
    EXPECT_EQ(largest, 0.0) << "m_k + beta (m_opt - m_k), to the bit";
  }
}

TEST(ModelBasedLaw, ConvergesOnTheStiffSurfaceWhereThePapersLawDiverges) {
  // stiff-surface: the paper's law grows (analysis_test: StiffSurfaceReallyDiverges). The model-based law
  // brings every joint's w_inf down trial after trial, joint 1 (contact) by more than 100x.
  Experiment experiment(testing::load_scenario("stiff-surface", {"learning.law=model_based"}));
  FeedforwardProfile m = experiment.learning_law().initial_profile(), next;
  TrialRecord record;
  std::vector<Vec3> w;
  constexpr int kTrials = 12;
  for (int k = 0; k < kTrials; ++k) {
    experiment.run_trial(k, m, record);
    w.push_back(experiment.summarise(record).w_inf);
    experiment.learn(record, m, next);
    m.swap(next);
  }
  EXPECT_LT(w.back()[0], w.front()[0] / 100.0);
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_LT(w.back()[i], w.front()[i] / 100.0) << "joint " << i + 1;
    // Monotone until the rounding floor of the free joints (~1e-15 rad/s).
    for (int k = 1; k < kTrials; ++k) {
      const double before = w[static_cast<std::size_t>(k - 1)][i], after = w[static_cast<std::size_t>(k)][i];
      if (before > 1e-13) {
        EXPECT_LE(after, before) << "joint " << i + 1 << ", trial " << k;
      }
    }
  }
}

/// |zeros| of the z1 block (z1, z1_dot) of the learner's lifted map from m1 to w1 at step j of a trial:
/// the eigenvalues of A - B D^-1 C, the dynamics left when w1 is held at zero.
double largest_zero_in_contact(const Config& config) {
  Experiment experiment(config);
  TrialRecord record;
  experiment.run_trial(0, experiment.learning_law().initial_profile(), record);
  const LiftedSystem system = ModelBasedLaw(config).linearise(record);
  double largest = 0.0;
  for (int j = 0; j < record.steps(); ++j) {
    const auto s = static_cast<std::size_t>(j);
    if (!(record.force_true[s][0] > 1.0)) continue;  // in contact
    Eigen::Matrix2d A;
    A << system.A[s](0, 0), system.A[s](0, 3), system.A[s](3, 0), system.A[s](3, 3);
    const Eigen::Vector2d B(system.B[s](0, 0), system.B[s](3, 0));
    const Eigen::RowVector2d C(system.C[s](0, 0), system.C[s](0, 3));
    const Eigen::Matrix2d zero_dynamics = A - B * C / system.D[s](0, 0);
    largest = std::max(largest, zero_dynamics.eigenvalues().cwiseAbs().maxCoeff());
  }
  return largest;
}

TEST(ModelBasedLaw, StiffContactPutsAZeroOfTheImpedanceErrorOutsideTheUnitCircle) {
  // Why the paper's one-step law fails on steel: holding w_hat_2 of joint 1 at zero in contact is unstable
  // (non-minimum phase) at k = 1e6, stable at the default k = 1e4.
  const double stiff = largest_zero_in_contact(testing::load_scenario("stiff-surface", {"learning.law=model_based"}));
  const double soft = largest_zero_in_contact(testing::load_scenario("", {"learning.law=model_based"}));
  EXPECT_GT(stiff, 1.01);
  EXPECT_LT(stiff, 1.05);
  EXPECT_LT(soft, 0.97);
  RecordProperty("largest_zero_stiff", std::to_string(stiff));
  RecordProperty("largest_zero_default", std::to_string(soft));
  std::printf("largest |zero| of w_1 in contact: stiff-surface %.4f, default %.4f\n", stiff, soft);
}

TEST(ModelBasedLaw, AtTheStiffestSurfaceTheControlPeriodSetsWhatCanBeLearned) {
  // k = 1e7 N/m^1.5 at Delta = 5 / f_s: an impact is over within one control period, so holding w_1 at zero
  // through it is far from minimum phase (|z| ~ 1.45): the model's own inverse diverges, and within the drive's
  // effort limits no m reaches much below m_0's error (the law stalls, x1.7). Controlling at Delta = 1 / f_s
  // (the same task, 3600 steps) brings the zero back to the unit circle and the law learns as at k = 1e6.
  const std::vector<std::string> stiffest = {"learning.law=model_based", "surface.stiffness=1e7"};
  std::vector<std::string> faster = stiffest;
  faster.insert(faster.end(), {"task.control_period_samples=1", "task.steps=3600"});
  EXPECT_GT(largest_zero_in_contact(testing::load_scenario("", stiffest)), 1.3);
  const Config config = testing::load_scenario("", faster);
  EXPECT_LT(largest_zero_in_contact(config), 1.02);
  Experiment experiment(config);
  FeedforwardProfile m = experiment.learning_law().initial_profile(), next;
  TrialRecord record;
  std::vector<double> w1;
  for (int k = 0; k < 12; ++k) {  // trial 1 bounces (w1 x10), then every trial lower
    experiment.run_trial(k, m, record);
    w1.push_back(experiment.summarise(record).w_true_inf[0]);
    experiment.learn(record, m, next);
    m.swap(next);
  }
  EXPECT_LT(w1.back(), w1.front() / 100.0) << "joint 1 " << w1.front() << " -> " << w1.back();
}

TEST(ModelBasedLaw, CheckPredictsNoGrowthOnTheStiffSurface) {
  const ConvergenceAnalysis analysis =
      check_before_trials(testing::load_scenario("stiff-surface", {"learning.law=model_based"}));
  EXPECT_TRUE(analysis.converges) << analysis.verdict;
  EXPECT_LE(analysis.peak_growth, 1.0 + 1e-12);
  EXPECT_LT(analysis.lifted_spectral_radius, 1.0);
  EXPECT_FALSE(analysis.lifted_inf_norm_formed);
}

TEST(ModelBasedLaw, GradientUpdateDoesNotRaiseTheErrorOnTheIdealTask) {
  // gamma = beta / |Q^(1/2) P|^2: in the linear model the Q-norm of w cannot grow.
  Experiment experiment(
      testing::load_scenario("ideal", {"learning.law=model_based", "learning.model_based.update=gradient"}));
  FeedforwardProfile m = experiment.learning_law().initial_profile(), next;
  TrialRecord record;
  std::vector<Vec3> w;
  for (int k = 0; k < 6; ++k) {
    experiment.run_trial(k, m, record);
    w.push_back(experiment.summarise(record).w_inf);
    experiment.learn(record, m, next);
    m.swap(next);
  }
  for (int i = 0; i < kJoints; ++i) EXPECT_LT(w.back()[i], w.front()[i]) << "joint " << i + 1;
}

}  // namespace
}  // namespace mrlc

namespace mrlc {
namespace {

TEST(ModelBasedConfig, EveryKeyHasItsRange) {
  // Refused with the key and its range, as every key of the configuration (exit 2 from the programs).
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"learning.model_based.lambda=0", "must be in (0, 1e+06] (got 0)"},
      {"learning.model_based.step=2", "must be in (0, 2) (got 2)"},
      {"learning.model_based.model_iterations=0", "must be in [1, 50]"},
      {"learning.model_based.model_substeps=1001", "must be in [1, 1000]"},
      {"learning.model_based.model_mass_scale=20", "must be in [0.1, 10]"},
      {"learning.model_based.model_stiffness_scale=0", "must be in [0.01, 100]"},
      {"learning.model_based.update=newton", "expected one of norm_optimal, gradient"},
      {"learning.model_based.contact=guessed", "expected one of measured, configured"},
  };
  for (const auto& [set, reason] : refused) {
    try {
      testing::load_scenario("", {set});
      ADD_FAILURE() << set << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key_path(), set.substr(0, set.find('='))) << set;
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
    }
  }
  const Config config = testing::load_scenario("");
  EXPECT_EQ(config.learning.model_based.update, ModelBasedConfig().update);  // the yaml equals config.h's defaults
  EXPECT_EQ(config.learning.model_based.lambda, ModelBasedConfig().lambda);
  EXPECT_EQ(config.learning.model_based.step, ModelBasedConfig().step);
  EXPECT_EQ(config.learning.model_based.model_iterations, ModelBasedConfig().model_iterations);
  EXPECT_EQ(config.learning.model_based.model_substeps, ModelBasedConfig().model_substeps);
  EXPECT_EQ(config.learning.model_based.contact, ModelBasedConfig().contact);
  EXPECT_EQ(testing::load_scenario("paper").learning.model_based.step, 0.07);
}

}  // namespace
}  // namespace mrlc
