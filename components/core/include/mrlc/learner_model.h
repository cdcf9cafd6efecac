// The learner's own model of the closed loop, for the model-based learning laws (model_based_law.h).
//
// The servo (44), the SCARA dynamics (38)-(40) and a Hertz contact, integrated over one control period
// as the plant is (command held, RK4), with the learner's nominal parameters: the configured plant with
// its masses optionally scaled (a deliberately wrong model), and a contact either as configured or fitted
// to the last trial's measured force and position. Unlike the simulated plant it also returns the exact
// Jacobians of its one-period map, propagated analytically through every RK4 stage:
//
//   x(j+1) = F(x(j), m(j)),   A_j = dF/dx(j) (servo included: u = K_p (theta_d - theta) + K_v (...) + m),
//                             B_j = dF/dm(j)
//
// These are the blocks of the lifted map P from m to w_hat_2 (analysis.h), without finite differences.
#pragma once

#include <vector>

#include "mrlc/config.h"
#include "mrlc/contact.h"
#include "mrlc/scara.h"
#include "mrlc/servo.h"
#include "mrlc/types.h"

namespace mrlc {

/// The surface as the learner believes it: f1 = k d^e (+ lambda d^e d_dot), d = height - z1.
struct ContactBelief {
  SurfaceConfig surface;  ///< stiffness, exponent, damping, enabled (height_m unused: see height_m below)
  double height_m = 0.0;  ///< x_s [m]
  bool fitted = false;    ///< true when fitted to measured force and position (else as configured)
  int samples = 0;        ///< contact samples the fit used
};

/// Fits f1 = k (h - z1)^e to the samples (z1_hat(j), f1_hat(j)) of a trial with f1_hat above a fifth of its
/// largest value: f1^(1/e) = k^(1/e) h - k^(1/e) z1 is a straight line in z1, so one least-squares line gives
/// k and h (e and the damping as configured). Fewer than 8 such samples, or a line that does not fall
/// with z1, and the belief stays `fallback` (fitted = false).
ContactBelief fit_contact(const std::vector<Vec6>& measured, const std::vector<Vec3>& force_measured,
                          const ContactBelief& fallback);

class LearnerModel {
 public:
  /// plant: the learner's plant parameters; substeps: RK4 steps per period in the model.
  LearnerModel(const PlantConfig& plant, const ServoConfig& servo, double dt, int substeps);

  /// One period of the closed loop from x with feedforward m under the desired state x_d (servo (44) on the
  /// model's own state, as on an exact measurement). A, B: its Jacobians, if asked for.
  Vec6 step(const Vec6& x, const Vec6& desired, const Vec3& feedforward, const ContactBelief& contact,
            Mat6* A = nullptr, Mat63* B = nullptr) const;
  /// One period of the plant alone under a held command (no servo); dx, du: Jacobians, if asked for.
  Vec6 advance(const Vec6& x, const Vec3& command, const ContactBelief& contact, Mat6* dx = nullptr,
               Mat63* du = nullptr) const;
  /// The contact force the model predicts at a state, and df/dx if asked for.
  Vec3 force(const Vec6& x, const ContactBelief& contact, Mat36* dfdx = nullptr) const;

  /// x_dot = g(x, tau) of (38) for a held effort tau, with dg/dx and dg/dtau.
  Vec6 derivative(const Vec6& x, const Vec3& effort, const ContactBelief& contact, Mat6* J, Mat63* G) const;

  const ScaraModel& model() const { return model_; }
  const ServoLaw& servo() const { return servo_; }
  double dt() const { return dt_; }

 private:
  ScaraModel model_;
  ServoLaw servo_;
  double dt_;
  int substeps_;
};

}  // namespace mrlc
