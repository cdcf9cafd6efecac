// Model-based MRLC (learning.law: model_based): the learner chooses the next feedforward with its own
// model of the closed loop (learner_model.h), on the same impedance error w_hat_2 (52) and the same servo
// (44) as the paper's law (11)/(51).
//
// After trial k the learner knows x_hat_k(0..N), f_hat_k(0..N) and m_k. Its model, with the contact fitted
// to that trial's force and position (or as configured), is corrected by what it got wrong along the
// trial: the one-period residual d_k(j) = x_hat_k(j+1) - F(x_hat_k(j), m_k(j)) and the force residual
// f_hat_k(j) - f_model(x_hat_k(j)). The corrected model
//     x(j+1) = F(x(j), m(j)) + d_k(j),   w(j) = w_hat_2 of (52) on x and f_model(x) + (f_hat_k - f_model(x_hat_k))
// replays trial k exactly at m = m_k; its w(m) is the learner's prediction of the next trial's error, and
// each real trial teaches only what the model got wrong.
//
// update: norm_optimal (Amann, Owens and Rogers' norm-optimal ILC, on the impedance error):
//     m_opt = argmin_m  |w(m)|_Q^2 + lambda |m - m_k|^2,   Q = diag(M_ii / Delta)^2,   m_{k+1} = m_k + beta (m_opt -
//     m_k)
// (w weighted as the force that removes it within one period, so lambda is dimensionless: with no dynamics
// beyond one period, norm_optimal is (11) with rho = beta / (1 + lambda)). Solved on the nonlinear corrected
// model: first its exact inverse, the m that zeroes its w, found step by step (causality: m(j) reaches w(j)
// through x(j+1) alone), then the best point on the line from m_k to it, then Gauss-Newton iterations, each
// one linearised along the model's own predicted trajectory and solved by the Riccati recursion of
// lifted_system.h in O(N n^3). The contact onset, and on a stiff surface the bouncing of the target
// impedance, move inside the model, not only from trial to trial.
//
// update: gradient: m_{k+1} = m_k - gamma P' Q w_hat_k, gamma = beta / |Q^(1/2) P|^2, P along the measured
// trial: for the linear model the error cannot grow for 0 < beta < 2 (|I - gamma P P' Q| <= 1 in the Q-norm).
//
// Both are the identity map of m at w = 0, so w = 0 stays the fixed point whatever the model's errors; the
// convergence analysis (analysis.h) predicts the rate from the real and the model's lifted maps.
#pragma once

#include <string>
#include <vector>

#include "mrlc/config.h"
#include "mrlc/learner_model.h"
#include "mrlc/lifted_system.h"
#include "mrlc/reference_model.h"
#include "mrlc/trial_record.h"

namespace mrlc {

/// The learner's plant parameters: the configured plant with its masses scaled (model_mass_scale).
PlantConfig learner_plant(const Config& config);

class ModelBasedLaw {
 public:
  explicit ModelBasedLaw(const Config& config);

  /// What one update did (for tests, the analysis and the benchmark).
  struct Report {
    ContactBelief contact;
    int iterations = 0;             ///< Gauss-Newton iterations taken
    double cost_before = 0.0;       ///< |w|_Q^2 of the last trial, on the corrected model
    double cost_after = 0.0;        ///< the objective at m_opt: |w|_Q^2 + lambda |m_opt - m_k|^2
    double error_cost_after = 0.0;  ///< |w|_Q^2 the corrected model predicts at m_opt
    double gain_squared = 0.0;      ///< gradient: |Q^(1/2) P|^2
  };

  /// m_{k+1} from m_k and the trial's measured signals. False (next untouched) if no finite update exists.
  bool update(const TrialRecord& record, const FeedforwardProfile& current, FeedforwardProfile& next,
              Report* report = nullptr) const;

  /// The model's lifted map from m to w_hat_2 along the measured trajectory of a trial (the first
  /// linearisation of update()), with the contact it used.
  LiftedSystem linearise(const TrialRecord& record, ContactBelief* contact = nullptr) const;
  /// The linear update dm = m_{k+1} - m_k that the law takes from an error w on a lifted map:
  /// -(P'QP + lambda I)^-1 P'Q w (norm_optimal) or -gamma P'Q w (gradient). False if not finite.
  bool linear_step(const LiftedSystem& system, const Profile& w, Profile& dm) const;

  const Mat3& weight() const { return Q_; }
  const LearnerModel& model() const { return model_; }
  ContactBelief configured_contact() const { return configured_; }
  ContactBelief contact_for(const TrialRecord& record) const;

 private:
  struct Prediction;
  void predict(const TrialRecord& record, const ContactBelief& contact, const std::vector<Vec6>& state_residual,
               const Profile& force_residual, const FeedforwardProfile& m, const FeedforwardProfile& m_k,
               bool with_jacobians, Prediction& out) const;

  void invert(const TrialRecord& record, const ContactBelief& contact, const std::vector<Vec6>& state_residual,
              const Profile& force_residual, const FeedforwardProfile& m_k, FeedforwardProfile& m) const;
  Vec3 within_effort(const Vec6& desired, const Vec6& x, const Vec3& m) const;

  ModelBasedConfig config_;
  ReferenceModel reference_;
  LearnerModel model_;
  ContactBelief configured_;
  Mat3 Q_, R_;
};

}  // namespace mrlc
