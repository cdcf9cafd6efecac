// Discrete-time reference model (5)/(46): the target impedance (45) sampled at Delta.
//
// With the error state e = x_d - x = [theta_d - theta; theta_dot_d - theta_dot] and f the contact force
// on the robot (positive pushing it out of the surface), (45) reads
//   M_m e_ddot + C_m e_dot + K_m e = -f,   i.e.   s_dot = A s + B f,
//   A = [0 I; -M_m^-1 K_m  -M_m^-1 C_m],   B = [0; -M_m^-1].
// The discrete model is e(j+1) = G_m e(j) + H_m f(j), by Euler (49) or by exact zero-order hold.
// (The paper's (46) writes the lower block as theta_dot - theta_dot_d; that is a typo: (49) and (52)
// follow from x_d - x in both blocks, as in (5).)
#pragma once

#include "mrlc/config.h"
#include "mrlc/types.h"

namespace mrlc {

struct ReferenceModel {
  Mat6 G_m;
  Mat63 H_m;
  Vec3 mass_Mm, damping_Cm, stiffness_Km;  ///< diagonals of (45), kept for (52) and reports.
  double dt;                               ///< Delta [s].

  /// Builds G_m, H_m. Throws std::invalid_argument when the model is not asymptotically stable
  /// (spectral radius of G_m >= 1) or a parameter is not positive; the message says which joint and why.
  static ReferenceModel make(const ReferenceModelConfig& config, double dt);

  /// Spectral radius of G_m.
  double spectral_radius() const;
};

}  // namespace mrlc
