#include "mrlc/analysis.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

#include "mrlc/model_based_law.h"

namespace mrlc {

namespace {

using Matrix = Eigen::MatrixXd;

/// Central-difference Jacobians of the closed-loop step map x(j+1) = F(x(j), m(j)) at step j.
struct StepJacobians {
  Mat6 A;   // dx(j+1) / dx(j)
  Mat63 B;  // dx(j+1) / dm(j)
  Mat36 F;  // df(j) / dx(j)
};

/// The plant that runs the trials (the experiment's engine, analytic or MuJoCo), evaluated from any state: a
/// copy of it, reset there, one period under a command. So the check linearises that plant, and the
/// model-based law's prediction compares it with the learner's model (ModelBasedMap).
class EngineProbe {
 public:
  explicit EngineProbe(const PhysicsEngine& engine) : engine_(engine.clone()) {}
  Vec6 advance(const Vec6& x, const Vec3& command, double surface_height) {
    engine_->reset(x, surface_height);
    engine_->step(command, Vec3::Zero());
    return engine_->state();
  }
  Vec3 force(const Vec6& x, double surface_height) {
    engine_->reset(x, surface_height);
    return engine_->contact_force();
  }

 private:
  std::unique_ptr<PhysicsEngine> engine_;
};

StepJacobians linearise_step(const Experiment& experiment, EngineProbe& plant, const Vec6& x, const Vec6& desired,
                             const Vec3& feedforward, double surface_height) {
  const ServoLaw& servo = experiment.servo();
  auto closed_loop = [&](const Vec6& state, const Vec3& m) {
    return plant.advance(state, servo.command(desired, state, m), surface_height);
  };
  auto force = [&](const Vec6& state) { return plant.force(state, surface_height); };
  // Steps scaled to each variable's size: ~1e-7 m or rad, 1e-6 per second, 1e-4 of a command unit.
  constexpr double kPositionStep = 1e-7, kVelocityStep = 1e-6, kCommandStep = 1e-4;
  StepJacobians J;
  for (int i = 0; i < kState; ++i) {
    const double h = i < kJoints ? kPositionStep : kVelocityStep;
    Vec6 plus = x, minus = x;
    plus[i] += h;
    minus[i] -= h;
    J.A.col(i) = (closed_loop(plus, feedforward) - closed_loop(minus, feedforward)) / (2.0 * h);
    J.F.col(i) = (force(plus) - force(minus)) / (2.0 * h);
  }
  for (int i = 0; i < kJoints; ++i) {
    Vec3 plus = feedforward, minus = feedforward;
    plus[i] += kCommandStep;
    minus[i] -= kCommandStep;
    J.B.col(i) = (closed_loop(x, plus) - closed_loop(x, minus)) / (2.0 * kCommandStep);
  }
  return J;
}

/// The first step j at which a value of the trial is not finite, with what it was; -1 if none.
int first_non_finite_step(const TrialRecord& record, std::string& what) {
  const auto bad = [](const auto& series, std::size_t j) { return j < series.size() && !series[j].allFinite(); };
  for (std::size_t j = 0; j < record.true_state.size(); ++j) {
    const std::pair<bool, const char*> checks[] = {{bad(record.true_state, j), "the simulated state x(j)"},
                                                   {bad(record.measured, j), "the measured state"},
                                                   {bad(record.force_true, j), "the contact force"},
                                                   {bad(record.force_measured, j), "the measured force"},
                                                   {bad(record.command, j), "the command u(j)"},
                                                   {bad(record.feedforward, j), "the feedforward m(j)"},
                                                   {bad(record.impedance_error, j), "the impedance error w_hat(j)"},
                                                   {bad(record.desired, j), "the reference x_d(j)"}};
    for (const auto& check : checks) {
      if (check.first) {
        what = check.second;
        return static_cast<int>(j);
      }
    }
  }
  return -1;
}

/// The analysis of a configuration whose numbers are not finite where: no figure of it means anything,
/// so they are all NaN, and the verdict says where it arose.
ConvergenceAnalysis numerically_unstable(const std::string& where) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  ConvergenceAnalysis result;
  result.p_bar = result.lifted_inf_norm = result.lifted_spectral_radius = kNaN;
  result.peak_growth = result.horizon_ratio = kNaN;
  result.converges = false;
  result.verdict = "numerically unstable: " + where + "; no convergence can be predicted from it";
  return result;
}

/// Thrown by a step of the analysis where a number is not finite: the analysis stops there and reports
/// numerically_unstable(where), since a verdict computed from NaNs would mean nothing.
struct NotFinite {
  std::string where;
};

/// Refuses a trial holding a value that is not finite (the plant's integration diverged or overflowed).
void require_finite_trial(const TrialRecord& record) {
  std::string what;
  if (const int j = first_non_finite_step(record, what); j >= 0) {
    std::ostringstream where;
    where << what << " of the analysed trial is not finite from step " << j << " of " << record.steps()
          << " (the integration of the plant diverged or overflowed; see plant.substeps and the stiffness, friction "
             "and gains)";
    throw NotFinite{where.str()};
  }
}

/// How many rows of w the learning law reads at each step: the velocity rows w_2 when L1 = 0 (the impedance
/// form (51) of (47), error (52)), and always for the model-based law; all six rows of (48) otherwise.
int learned_rows(const LearningLaw& learning, const TrialRecord& record, bool model_based) {
  bool uses_position_rows = false;
  for (int j = 0; j < record.steps() && !uses_position_rows && !model_based; ++j)
    uses_position_rows = !learning.gain()(record.measured[static_cast<std::size_t>(j)]).leftCols<kJoints>().isZero();
  return uses_position_rows ? kState : kJoints;
}

/// The closed loop (servo (44), sampled plant (41), contact) linearised along the trial, step by step, and
/// the output map of the error the law learns from: for the impedance error (48), whose perturbation is
/// dw(j) = -dx(j+1) + (G_m - H_m F_j) dx(j), the output map is G_m - H_m F_j; for the trajectory-ILC
/// baseline, x_d(j+1) - x(j+1), whose perturbation is -dx(j+1), and without learning, it is zero.
struct LinearisedTrial {
  std::vector<StepJacobians> jacobians;
  std::vector<Mat6> output_map;
};

LinearisedTrial linearise_trial(const Experiment& experiment, const TrialRecord& record, bool impedance_error) {
  const ReferenceModel& model = experiment.reference_model();
  const int N = record.steps();
  LinearisedTrial trial{std::vector<StepJacobians>(static_cast<std::size_t>(N)),
                        std::vector<Mat6>(static_cast<std::size_t>(N), Mat6::Zero())};
  EngineProbe plant(experiment.engine());
  for (int j = 0; j < N; ++j) {
    const auto s = static_cast<std::size_t>(j);
    StepJacobians& J = trial.jacobians[s];
    J = linearise_step(experiment, plant, record.true_state[s], record.desired[s], record.feedforward[s],
                       record.surface_height);
    if (impedance_error) trial.output_map[s] = model.G_m - model.H_m * J.F;
    if (!J.A.allFinite() || !J.B.allFinite() || !trial.output_map[s].allFinite())
      throw NotFinite{"the linearisation of the closed loop at step " + std::to_string(j) + " of " + std::to_string(N) +
                      " is not finite"};
  }
  return trial;
}

/// P (rN x 3N), block lower-triangular, dw = P dm: column block l is the response of the r learned rows of
/// w to a unit m(l), carried through the step Jacobians of the steps after l.
Matrix lifted_response(const LinearisedTrial& trial, int r) {
  const int N = static_cast<int>(trial.jacobians.size());
  Matrix P = Matrix::Zero(r * N, kJoints * N);
  for (int l = 0; l < N; ++l) {
    Mat63 dx_next = trial.jacobians[static_cast<std::size_t>(l)].B;  // dx(l+1)
    P.block(r * l, kJoints * l, r, kJoints) = -dx_next.bottomRows(r);
    for (int i = l + 1; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const Mat63 dx = dx_next;
      dx_next = trial.jacobians[s].A * dx;
      P.block(r * i, kJoints * l, r, kJoints) = (-dx_next + trial.output_map[s] * dx).bottomRows(r);
    }
  }
  return P;
}

/// Products of the step Jacobians over the trial can overflow although each one is finite.
void require_finite_response(const Matrix& P) {
  if (!P.allFinite())
    throw NotFinite{"the lifted map P (response of w to m, products of the step Jacobians) is not finite"};
}

/// The model-based law's trial-to-trial map, applied rather than formed, since its update is not causal
/// (it solves for the whole profile at once): T w = w + P dm(w), with dm(w) the law's own linear step on
/// the learner's lifted map P_m along the same trial (its model, contact fitted to the trial): for
/// norm_optimal T = I - beta P (P_m' Q P_m + lambda I)^-1 P_m' Q, for gradient T = I - gamma P P_m' Q. With
/// an exact model (P_m = P) every eigenvalue of T is in [1 - beta, 1) (norm_optimal) or in (1 - beta, 1];
/// the difference between the two maps is what the model gets wrong, and what the prediction measures.
class ModelBasedMap {
 public:
  ModelBasedMap(const Experiment& experiment, const TrialRecord& record, const Matrix& P)
      : law_(experiment.config()),
        model_map_(law_.linearise(record)),
        P_(P),
        N_(record.steps()),
        beta_(experiment.config().learning.model_based.step),
        norm_optimal_(experiment.config().learning.model_based.update == ModelBasedConfig::Update::kNormOptimal) {}

  /// out = T v: the learner's dm for an error v (NaN, for no finite step), then v + P dm.
  void apply(const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
    Profile profile(static_cast<std::size_t>(N_)), dm;
    for (int j = 0; j < N_; ++j) profile[static_cast<std::size_t>(j)] = v.segment<kJoints>(kJoints * j);
    Eigen::VectorXd step = Eigen::VectorXd::Zero(kJoints * N_);
    if (law_.linear_step(model_map_, profile, dm)) {
      for (int j = 0; j < N_; ++j) step.segment<kJoints>(kJoints * j) = dm[static_cast<std::size_t>(j)];
      if (norm_optimal_) step *= beta_;
    } else {
      step.setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    out.noalias() = P_ * step;
    out += v;
  }

  bool norm_optimal() const { return norm_optimal_; }

  /// The spectral radius of T, by power iteration: |T^k v|^(1/k) from a fixed start, k = kPowerIterations.
  double spectral_radius() const {
    constexpr int kPowerIterations = 40;
    Eigen::VectorXd v = Eigen::VectorXd::Ones(kJoints * N_), image(kJoints * N_);
    double log_growth = 0.0;
    for (int k = 0; k < kPowerIterations; ++k) {
      v /= v.norm();
      apply(v, image);
      log_growth += std::log(image.norm());
      v.swap(image);
      if (!v.allFinite()) throw NotFinite{"the model-based learning map applied to a unit error is not finite"};
    }
    return std::exp(log_growth / kPowerIterations);
  }

 private:
  ModelBasedLaw law_;
  LiftedSystem model_map_;
  const Matrix& P_;
  int N_;
  double beta_;
  bool norm_optimal_;
};

/// The lifted trial-to-trial map of the law (11) with learning gain L(x_hat(j)):
/// T = (1 - psi) I + P L, L = blockdiag(L(x_hat(j))) on the learned rows (without learning, (1 - psi) I).
Matrix lifted_learning_map(const LearningLaw& learning, const TrialRecord& record, const Matrix& P, int r,
                           bool learns) {
  const int N = record.steps();
  Matrix T = Matrix::Zero(r * N, r * N);
  for (int j = 0; j < N && learns; ++j) {
    const Eigen::Matrix<double, kJoints, Eigen::Dynamic> Lj =
        learning.gain()(record.measured[static_cast<std::size_t>(j)]).rightCols(r);
    T.block(r * j, r * j, r * (N - j), r).noalias() = P.block(r * j, kJoints * j, r * (N - j), kJoints) * Lj;
  }
  T.diagonal().array() += 1.0 - learning.forgetting_factor();
  return T;
}

/// The spectral radius of the block lower-triangular T: the largest of its diagonal blocks'. The eigenvalues
/// of the block (1 - psi) I_r + P_jj L_j are those of the input-space block (1 - psi) I_3 + L_j P_jj plus,
/// when r = 6, three equal to 1 - psi: the rows of w that m(j) cannot move within one step, which stay as
/// they are rather than grow. Learning converges with the input block.
double diagonal_block_spectral_radius(const LearningLaw& learning, const TrialRecord& record, const Matrix& P, int r,
                                      bool learns) {
  const double psi = learning.forgetting_factor();
  double radius = 0.0;
  for (int j = 0; j < record.steps(); ++j) {
    const auto s = static_cast<std::size_t>(j);
    Mat3 block = (1.0 - psi) * Mat3::Identity();
    if (learns) block += learning.gain()(record.measured[s]).rightCols(r) * P.block(r * j, kJoints * j, r, kJoints);
    radius = std::max(radius, block.eigenvalues().cwiseAbs().maxCoeff());
    if (!std::isfinite(radius))
      throw NotFinite{"the eigenvalues of the diagonal block of T at step " + std::to_string(j) + " are not finite"};
  }
  return radius;
}

/// The error of the analysed trial that the law learns from, on the learned rows: the impedance error w_hat
/// of (48) (w_hat_2 of (52) when r = 3), or x_d(j+1) - x_hat(j+1) for the trajectory-ILC baseline.
Eigen::VectorXd observed_error(const TrialRecord& record, bool trajectory, int r) {
  const int N = record.steps();
  Eigen::VectorXd w(r * N);
  for (int j = 0; j < N; ++j) {
    const auto s = static_cast<std::size_t>(j);
    w.segment(r * j, r) = trajectory ? Vec6(record.desired[s + 1] - record.measured[s + 1]).tail(r)
                                     : Vec6(record.impedance_error[s]).tail(r);
  }
  if (!w.allFinite()) throw NotFinite{"the observed error w of the analysed trial is not finite"};
  return w;
}

/// sup_j of each joint's velocity row (w_hat_2 of (52)) on its own, since the joints' errors have
/// different units.
Vec3 joint_sup(const Eigen::VectorXd& v, int r) {
  const int N = static_cast<int>(v.size()) / r;
  Vec3 sup = Vec3::Zero();
  for (int j = 0; j < N; ++j) sup = sup.cwiseMax(v.segment<kJoints>(r * j + r - kJoints).cwiseAbs());
  return sup;
}

/// Iterates the observed error w under the map T, trial after trial up to the horizon, and keeps each
/// trial's joint_sup (k = 0 is the observed trial). A map that grows fast enough overflows within the
/// horizon: the error then grows beyond any limit, and the iteration stops there (its NaNs would otherwise
/// compare as no growth at all). Returns the trial of the overflow, or -1.
template <class Map>
int predict_error(const Map& map, Eigen::VectorXd w, int r, int horizon_trials, std::vector<Vec3>& predicted_sup) {
  predicted_sup.push_back(joint_sup(w, r));
  Eigen::VectorXd next(w.size());
  for (int k = 1; k <= horizon_trials; ++k) {
    map(w, next);
    w.swap(next);
    if (!w.allFinite()) return k;
    predicted_sup.push_back(joint_sup(w, r));
  }
  return -1;
}

/// The largest growth of any joint's predicted sup-norm over its observed one (where and when), and the
/// largest ratio at the horizon; both infinite when the prediction overflowed.
void measure_growth(ConvergenceAnalysis& result, int overflow_trial) {
  const Vec3& w0 = result.predicted_sup.front();
  for (int i = 0; i < kJoints; ++i) {
    if (!(w0[i] > 0.0)) continue;  // a joint with no error to start from cannot grow in a linear map
    result.horizon_ratio = std::max(result.horizon_ratio, result.predicted_sup.back()[i] / w0[i]);
    for (std::size_t k = 0; k < result.predicted_sup.size(); ++k) {
      const double growth = result.predicted_sup[k][i] / w0[i];
      if (growth > result.peak_growth) {
        result.peak_growth = growth;
        result.peak_trial = static_cast<int>(k);
        result.peak_joint = i + 1;
      }
    }
  }
  if (overflow_trial > 0) {
    result.peak_growth = result.horizon_ratio = std::numeric_limits<double>::infinity();
    result.peak_trial = overflow_trial;
  }
}

/// The verdict, in order of the checks: (16) (the condition of the law (11), not of the model-based law),
/// the spectral radius, the transient growth, the decrease at the horizon; sets converges when all pass.
void give_verdict(ConvergenceAnalysis& result, LearningConfig::Law law, bool norm_optimal, int overflow_trial,
                  const AnalysisConfig& config) {
  const bool model_based = law == LearningConfig::Law::kModelBased;
  std::ostringstream verdict;
  if (law == LearningConfig::Law::kNone) {
    verdict << "no learning (learning.law: none): every trial repeats trial 0";
  } else if (!model_based && !(result.p_bar < 1.0)) {
    verdict << "condition (16) violated: p_bar = " << result.p_bar << " >= 1";
  } else if (!(result.lifted_spectral_radius < 1.0)) {
    verdict << "lifted map unstable: spectral radius " << result.lifted_spectral_radius << " >= 1";
  } else if (overflow_trial > 0) {
    verdict << "transient growth: the predicted error overflows (beyond 1e308) by trial " << overflow_trial
            << " (limit " << config.growth_limit << "x)";
  } else if (!(result.peak_growth <= config.growth_limit)) {
    verdict << "transient growth: the error of joint " << result.peak_joint << " is predicted to grow "
            << result.peak_growth << "x by trial " << result.peak_trial << " (limit " << config.growth_limit << "x)";
  } else if (!(result.horizon_ratio < 1.0)) {  // also catches an error that is zero from the start
    verdict << "no decrease within " << config.horizon_trials << " trials (ratio " << result.horizon_ratio << ")";
  } else {
    result.converges = true;
    if (model_based) {
      verdict << "convergence predicted: model-based " << (norm_optimal ? "norm_optimal" : "gradient")
              << ", spectral radius ~" << result.lifted_spectral_radius << ", error x" << result.horizon_ratio;
    } else {
      verdict << "convergence predicted: p_bar = " << result.p_bar << " < 1, error x" << result.horizon_ratio;
    }
    verdict << " after " << config.horizon_trials << " trials, peak growth x" << result.peak_growth;
  }
  result.verdict = verdict.str();
}

/// The analysis proper; a step that meets a number that is not finite throws NotFinite.
ConvergenceAnalysis analyse(const Experiment& experiment, const TrialRecord& record, const AnalysisConfig& config) {
  require_finite_trial(record);
  ConvergenceAnalysis result;
  const LearningLaw& learning = experiment.learning_law();
  result.p_bar = learning.p_bar(record.measured);
  if (!std::isfinite(result.p_bar)) throw NotFinite{"p_bar of (16) is not finite along the trial"};

  const LearningConfig::Law law = experiment.config().learning.law;
  const bool model_based = law == LearningConfig::Law::kModelBased;
  const bool learns = law != LearningConfig::Law::kNone;
  const int r = learned_rows(learning, record, model_based);
  result.lifted_dimension = r * record.steps();

  const LinearisedTrial trial =
      linearise_trial(experiment, record, law == LearningConfig::Law::kModelReference || model_based);
  const Matrix P = lifted_response(trial, r);
  if (learns) require_finite_response(P);
  const bool trajectory = law == LearningConfig::Law::kTrajectory;

  int overflow_trial = -1;
  bool norm_optimal = false;
  if (model_based) {
    // T is applied, not formed (3N applications of the map): ||T||_inf is reported as not available.
    const ModelBasedMap map(experiment, record, P);
    norm_optimal = map.norm_optimal();
    result.lifted_inf_norm = std::numeric_limits<double>::quiet_NaN();
    result.lifted_inf_norm_formed = false;
    result.lifted_spectral_radius = map.spectral_radius();
    overflow_trial =
        predict_error([&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { map.apply(v, out); },
                      observed_error(record, trajectory, r), r, config.horizon_trials, result.predicted_sup);
  } else {
    const Matrix T = lifted_learning_map(learning, record, P, r, learns);
    if (!T.allFinite()) throw NotFinite{"the lifted trial-to-trial map T is not finite"};
    result.lifted_inf_norm = T.cwiseAbs().rowwise().sum().maxCoeff();
    if (!std::isfinite(result.lifted_inf_norm)) throw NotFinite{"||T||_inf is not finite"};
    result.lifted_spectral_radius = diagonal_block_spectral_radius(learning, record, P, r, learns);
    overflow_trial =
        predict_error([&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { out.noalias() = T * v; },
                      observed_error(record, trajectory, r), r, config.horizon_trials, result.predicted_sup);
  }
  measure_growth(result, overflow_trial);
  give_verdict(result, law, norm_optimal, overflow_trial, config);
  return result;
}

}  // namespace

ConvergenceAnalysis analyse_convergence(const Experiment& experiment, const TrialRecord& record,
                                        const AnalysisConfig& config) {
  // A verdict computed from non-finite numbers would mean nothing (a NaN fails every comparison, so it could
  // even read "convergence predicted"): wherever one arises, in the trial, the linearisation, the lifted map
  // or the figures drawn from it, the configuration is reported as numerically unstable instead.
  try {
    return analyse(experiment, record, config);
  } catch (const NotFinite& e) {
    return numerically_unstable(e.where);
  }
}

ConvergenceAnalysis check_before_trials(const Config& config) {
  return check_before_trials(nominal(config),
                             std::make_unique<Plant>(config.plant, config.surface, config.task.control_period_s()));
}

ConvergenceAnalysis check_before_trials(const Config& config, std::unique_ptr<PhysicsEngine> engine) {
  // Trial 0 on the plant that will run (its engine), linearised there; the learner's own model stays
  // (38)-(40), so under another engine's contact the model-based prediction measures the mismatch.
  Experiment experiment(nominal(config), std::move(engine));
  TrialRecord record;
  experiment.run_trial(0, experiment.learning_law().initial_profile(), record);
  return analyse_convergence(experiment, record, config.analysis);
}

}  // namespace mrlc
