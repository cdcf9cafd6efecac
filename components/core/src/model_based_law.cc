#include "mrlc/model_based_law.h"

#include <Eigen/LU>
#include <cmath>

#include "mrlc/learning.h"

namespace mrlc {

PlantConfig learner_plant(const Config& config) {
  PlantConfig plant = config.plant;
  plant.link_mass_kg *= config.learning.model_based.model_mass_scale;
  plant.rotor_inertia *= config.learning.model_based.model_mass_scale;
  return plant;
}

namespace {

ContactBelief configured_belief(const Config& config) {
  ContactBelief belief;
  belief.surface = config.surface;
  belief.surface.height_variation_m = 0.0;
  belief.surface.stiffness *= config.learning.model_based.model_stiffness_scale;
  belief.height_m = config.surface.height_m;
  return belief;
}

}  // namespace

/// The corrected model's trial under a feedforward m: states, w_hat_2 of (52), the objective and, if asked
/// for, its lifted map along this trajectory.
struct ModelBasedLaw::Prediction {
  std::vector<Vec6> x;
  Profile w;
  LiftedSystem system;
  double error_cost = 0.0;  // |w|_Q^2
  double cost = 0.0;        // |w|_Q^2 + |m - m_k|_R^2
  bool finite = true;
  bool linearised = false;  // system holds the Jacobians along x
};

ModelBasedLaw::ModelBasedLaw(const Config& config)
    : config_(config.learning.model_based),
      reference_(ReferenceModel::make(config.reference_model, config.task.control_period_s())),
      model_(learner_plant(config), config.servo, config.task.control_period_s(),
             config.learning.model_based.model_substeps),
      configured_(configured_belief(config)) {
  // w_hat_2 weighted as the force that would remove it within one period, M_ii w / Delta (the Euler nu of
  // (43) inverted), at the start pose: joints in m/s and rad/s become comparable, and lambda dimensionless.
  const double dt = config.task.control_period_s();
  const Vec3 start(config.task.z1_start_m, config.task.theta_start[1], config.task.theta_start[2]);
  const Vec3 q = model_.model().mass_matrix(start).diagonal().cwiseQuotient(model_.model().config().drive_gain) / dt;
  Q_ = q.cwiseProduct(q).asDiagonal();
  R_ = config_.lambda * Mat3::Identity();
}

ContactBelief ModelBasedLaw::contact_for(const TrialRecord& record) const {
  if (config_.contact == ModelBasedConfig::Contact::kConfigured || !configured_.surface.enabled) return configured_;
  return fit_contact(record.measured, record.force_measured, configured_);
}

void ModelBasedLaw::predict(const TrialRecord& record, const ContactBelief& contact,
                            const std::vector<Vec6>& state_residual, const Profile& force_residual,
                            const FeedforwardProfile& m, const FeedforwardProfile& m_k, bool with_jacobians,
                            Prediction& out) const {
  const int N = record.steps();
  const auto n = static_cast<std::size_t>(N);
  out.x.resize(n + 1);
  out.w.resize(n);
  if (with_jacobians) out.system.resize(N);
  out.x[0] = record.measured[0];
  out.error_cost = 0.0;
  double step_cost = 0.0;
  Mat6 A;
  Mat63 B;
  Mat36 F;
  for (std::size_t j = 0; j < n; ++j) {
    const Vec6& x = out.x[j];
    out.x[j + 1] =
        model_.step(x, record.desired[j], m[j], contact, with_jacobians ? &A : nullptr, with_jacobians ? &B : nullptr) +
        state_residual[j];
    const Vec3 f = model_.force(x, contact, with_jacobians ? &F : nullptr) + force_residual[j];
    // (48)/(52): velocity rows of (x_d(j+1) - x(j+1)) - G_m (x_d(j) - x(j)) - H_m f(j).
    out.w[j] =
        impedance_error_2(impedance_error(reference_, record.desired[j], record.desired[j + 1], x, out.x[j + 1], f));
    if (with_jacobians) {
      // dw(j) = [-dx(j+1) + (G_m - H_m F_j) dx(j)]_velocity, dx(j+1) = A_j dx(j) + B_j dm(j).
      const Mat6 output = reference_.G_m - reference_.H_m * F - A;
      out.system.A[j] = A;
      out.system.B[j] = B;
      out.system.C[j] = output.bottomRows<kJoints>();
      out.system.D[j] = -B.bottomRows<kJoints>();
    }
    out.error_cost += out.w[j].dot(Q_ * out.w[j]);
    const Vec3 dm = m[j] - m_k[j];
    step_cost += dm.dot(R_ * dm);
  }
  out.cost = out.error_cost + step_cost;
  out.linearised = with_jacobians;
  out.finite = std::isfinite(out.cost) && out.x.back().allFinite();
}

Vec3 ModelBasedLaw::within_effort(const Vec6& desired, const Vec6& x, const Vec3& m) const {
  // A feedforward beyond what the drive can deliver changes nothing but the Jacobian (to zero): keep the
  // command within the effort limits.
  const PlantConfig& p = model_.model().config();
  const Vec3 u = model_.servo().command(desired, x, m);
  const Vec3 limit = p.effort_limit.cwiseQuotient(p.drive_gain);
  return m + (u.cwiseMax(-limit).cwiseMin(limit) - u);
}

void ModelBasedLaw::invert(const TrialRecord& record, const ContactBelief& contact,
                           const std::vector<Vec6>& state_residual, const Profile& force_residual,
                           const FeedforwardProfile& m_k, FeedforwardProfile& m) const {
  // The corrected model is causal and m(j) reaches w(j) directly, through x(j+1) (D_j = -[B_j]_velocity,
  // invertible: A3's unique m_e): the m that zeroes its w is found step by step, by Newton on three unknowns.
  const auto n = static_cast<std::size_t>(record.steps());
  m.resize(n);
  Vec6 x = record.measured[0];
  Mat6 A;
  Mat63 B;
  for (std::size_t j = 0; j < n; ++j) {
    const Vec3 f = model_.force(x, contact) + force_residual[j];
    Vec3 mj = within_effort(record.desired[j], x, m_k[j]);
    // Newton's first step with the Jacobian at m_k(j), then chords with the same one (x(j+1) is nearly
    // linear in m(j) within one period): a value-only step each.
    Vec6 next = model_.step(x, record.desired[j], mj, contact, &A, &B) + state_residual[j];
    const Eigen::PartialPivLU<Mat3> lu(B.bottomRows<kJoints>());
    for (int it = 0; it < 8; ++it) {
      const Vec3 w =
          impedance_error_2(impedance_error(reference_, record.desired[j], record.desired[j + 1], x, next, f));
      const Vec3 step = lu.solve(w);
      if (!step.allFinite()) break;
      const Vec3 updated = within_effort(record.desired[j], x, mj + step);
      if ((updated - mj).norm() <= 1e-13 * (1.0 + mj.norm())) break;
      mj = updated;
      next = model_.step(x, record.desired[j], mj, contact) + state_residual[j];
    }
    m[j] = mj;
    x = next;
  }
}

LiftedSystem ModelBasedLaw::linearise(const TrialRecord& record, ContactBelief* contact_used) const {
  // Along the measured trajectory: the corrected model replays it, so one prediction at m_k with zero
  // residuals evaluated at the measured states gives the Jacobians there.
  const ContactBelief contact = contact_for(record);
  if (contact_used != nullptr) *contact_used = contact;
  const int N = record.steps();
  LiftedSystem system;
  system.resize(N);
  Mat6 A;
  Mat63 B;
  Mat36 F;
  for (int j = 0; j < N; ++j) {
    const auto s = static_cast<std::size_t>(j);
    model_.step(record.measured[s], record.desired[s], record.feedforward[s], contact, &A, &B);
    model_.force(record.measured[s], contact, &F);
    const Mat6 output = reference_.G_m - reference_.H_m * F - A;
    system.A[s] = A;
    system.B[s] = B;
    system.C[s] = output.bottomRows<kJoints>();
    system.D[s] = -B.bottomRows<kJoints>();
  }
  return system;
}

bool ModelBasedLaw::linear_step(const LiftedSystem& system, const Profile& w, Profile& dm) const {
  if (config_.update == ModelBasedConfig::Update::kGradient) {
    // gamma = beta / |Q^(1/2) P|^2: the largest singular direction is the one that could overshoot.
    const double gain = lifted_gain_squared(system, Q_, 40);
    if (!(gain > 0.0) || !std::isfinite(gain)) return false;
    Profile Qw(w.size());
    for (std::size_t j = 0; j < w.size(); ++j) Qw[j] = Q_ * w[j];
    dm = system.apply_transpose(Qw);
    for (Vec3& v : dm) v *= -config_.step / gain;
  } else {
    const Profile zero(w.size(), Vec3::Zero());
    if (!solve_norm_optimal(system, Q_, R_, w, zero, dm)) return false;
  }
  for (const Vec3& v : dm)
    if (!v.allFinite()) return false;
  return true;
}

bool ModelBasedLaw::update(const TrialRecord& record, const FeedforwardProfile& current, FeedforwardProfile& next,
                           Report* report) const {
  const int N = record.steps();
  const auto n = static_cast<std::size_t>(N);
  const ContactBelief contact = contact_for(record);
  // What the model gets wrong along the trial, from measured signals only: the residuals that make the
  // corrected model replay trial k at m_k.
  std::vector<Vec6> state_residual(n);
  Profile force_residual(n);
  for (std::size_t j = 0; j < n; ++j) {
    state_residual[j] =
        record.measured[j + 1] - model_.step(record.measured[j], record.desired[j], current[j], contact);
    force_residual[j] = record.force_measured[j] - model_.force(record.measured[j], contact);
  }
  const bool gradient = config_.update == ModelBasedConfig::Update::kGradient;
  Prediction at, candidate_prediction;
  // At m_k the corrected model replays the trial: its Jacobians there are those of the measured trajectory.
  predict(record, contact, state_residual, force_residual, current, current, gradient, at);
  if (!at.finite) return false;
  Report local;
  local.contact = contact;
  local.cost_before = at.error_cost;
  const auto relinearise = [&](const FeedforwardProfile& m) {
    if (at.system.steps() != N || !at.linearised) {
      predict(record, contact, state_residual, force_residual, m, current, true, at);
    }
  };

  FeedforwardProfile m = current;
  if (gradient) {
    Profile dm;
    if (!linear_step(at.system, at.w, dm)) return false;
    local.gain_squared = lifted_gain_squared(at.system, Q_, 40);
    for (std::size_t j = 0; j < n; ++j) m[j] += dm[j];
    local.iterations = 1;
  } else {
    // Start from the model's own exact solution if it is better: the m that zeroes the corrected model's
    // w (its cost is then lambda |m - m_k|^2 alone). Far from m_k, where the contact onset moved or the
    // surface bounces the model, Gauss-Newton from m_k alone would take many iterations to get there. With a
    // larger lambda the optimum lies between the two: the best of m_k + alpha (m_inverse - m_k), alpha = 1,
    // 1/2, 1/4, ..., on the corrected model's objective.
    FeedforwardProfile inverse, candidate(n);
    invert(record, contact, state_residual, force_residual, current, inverse);
    for (double alpha = 1.0; alpha > 1e-3; alpha *= 0.5) {
      for (std::size_t j = 0; j < n; ++j) candidate[j] = current[j] + alpha * (inverse[j] - current[j]);
      predict(record, contact, state_residual, force_residual, candidate, current, false, candidate_prediction);
      if (candidate_prediction.finite && candidate_prediction.cost < at.cost) {
        m = candidate;
        std::swap(at, candidate_prediction);
      } else if (m != current) {
        break;  // past the best along the line
      }
    }
    // Gauss-Newton on the corrected model: minimise |w(m)|_Q^2 + lambda |m - m_k|^2, each iteration a Riccati
    // solve along the model's current prediction; a step that does not lower the cost is halved.
    for (int it = 0; it < config_.model_iterations; ++it) {
      relinearise(m);
      Profile g(n), dm;
      for (std::size_t j = 0; j < n; ++j) g[j] = m[j] - current[j];
      if (!solve_norm_optimal(at.system, Q_, R_, at.w, g, dm)) break;
      bool accepted = false;
      double alpha = 1.0;
      for (int halving = 0; halving < 8 && !accepted; ++halving, alpha *= 0.5) {
        for (std::size_t j = 0; j < n; ++j) candidate[j] = m[j] + alpha * dm[j];
        predict(record, contact, state_residual, force_residual, candidate, current, false, candidate_prediction);
        if (candidate_prediction.finite && candidate_prediction.cost < at.cost) {
          accepted = true;
          m.swap(candidate);
          std::swap(at, candidate_prediction);
        }
      }
      if (!accepted) break;
      ++local.iterations;
    }
  }
  local.cost_after = at.cost;
  local.error_cost_after = at.error_cost;
  // A step beta < 1 towards the optimum: a learning rate against measurement noise (the law then integrates
  // a fraction beta of what it sees, as rho does in (11)); the gradient law's beta is in gamma.
  if (!gradient && config_.step != 1.0)
    for (std::size_t j = 0; j < n; ++j) m[j] = current[j] + config_.step * (m[j] - current[j]);
  for (const Vec3& v : m)
    if (!v.allFinite()) return false;
  next.swap(m);
  if (report != nullptr) *report = local;
  return true;
}

}  // namespace mrlc
