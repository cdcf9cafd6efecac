// The SEIKO TT3000 as an MJCF model (MuJoCo's XML), generated from the configuration's own numbers.
//
// The model is (38)-(40) of scara.h, body by body:
//
//   world    the surface: a plane at z = surface.height_m (the engine moves it per trial, geom_pos)
//   carriage slide joint z1 along +z, carrying everything; point mass m1
//   link2    hinge theta2 about +z at the carriage's origin; massless, its child elbow holds m2 at x = a2
//   link3    hinge theta3 about +z at the elbow; massless, its child tool holds m3 at x = a3 and the tool
//            sphere, whose lowest point is the end effector (so its penetration is x_s - z1, as in contact.h)
//
// Rotor inertia is each joint's armature, viscous friction its damping, gravity -g on z. MuJoCo refuses a
// moving body whose mass or principal inertia is below mjMINVAL (1e-15): the three point masses carry
// that inertia, so M differs from (40) by I = 1e-15 kg m^2 in M22 (2 I), M23 and M33 (I each), a relative
// 1e-14 of those entries (tests/mujoco: mj_fullM against ScaraModel::mass_matrix). The drives are general
// actuators with gain drive_gain and force range +-effort_limit: MuJoCo clamps gain x ctrl, so the joint
// gets clamp(K u, -limit, limit) exactly as ScaraModel::effort (a motor with gear = K would clamp u before
// the gear). The counterbalance is a fourth actuator with an affine bias (force = counterbalance, whatever
// its ctrl): a constant upward force on z1 that lives in the model file itself (qfrc_applied would be state
// outside it; gravcomp is MuJoCo 2.3). Integrator RK4, timestep = Delta / substeps.
//
// What MuJoCo has no element for is in <custom> numerics that the engine reads back from the compiled
// model: the end stops' one-sided spring-damper law (joint range = the limits, MuJoCo's own limits off),
// the surface's law (hertz mode), Delta and the substeps. Every configured number is printed once with
// %.17g, so it reads back exactly; the model is the one source of the engine's parameters.
#pragma once

#include <string>

#include "mrlc/config.h"
#include "mrlc/mujoco/contact_mode.h"

namespace mrlc {

/// The nominal force when the arm does not rest on the surface by its own weight [N] (rest_contact_force).
inline constexpr double kFallbackNominalForce_N = 1.0;
/// The impedance d of the native contact (solimp dmin = dmax): MuJoCo's smallest, mjMINIMP (README).
inline constexpr double kNativeImpedance = 1e-4;
/// The tool sphere's radius [m]: its lowest point is the end effector, so it changes nothing but the picture.
inline constexpr double kToolRadius_m = 0.005;

/// How the native contact stands for the configured surface at a nominal force (README "native contact").
struct NativeContact {
  double nominal_force_N = 0.0;    ///< F_nom, the force the surface's law is linearised at
  double penetration_m = 0.0;      ///< d0: k d0^e = F_nom
  double stiffness_N_per_m = 0.0;  ///< K = F_nom / d0, the secant: at F_nom the rest penetration is d0
  double damping_Ns_per_m = 0.0;   ///< B = lambda d0^e, the Hunt-Crossley damping at d0
  double impedance = 0.0;          ///< d of solimp (dmin = dmax, flat)
  double inverse_mass = 0.0;       ///< A = 1 / M11: the contact's inverse mass, J M^-1 J' with J = [1, 0, 0]
  double inverse_weight = 0.0;     ///< D: MuJoCo's body_invweight0 of the tool at qpos0, its diagApprox
  double solref[2] = {0.0, 0.0};   ///< direct form (-K c, -B c), c = d A + (1 - d) D
  double solimp[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
};

/// The surface's load when the arm rests on it without a command: (m1 + m2 + m3) g - counterbalance, or
/// kFallbackNominalForce_N when the counterbalance carries the whole arm [N].
double rest_contact_force(const PlantConfig& plant);
/// The rest force of the configured task: the weight left by the counterbalance plus what the PD servo (44)
/// pushes, K_drive (K_p (x_s - d - z1_min) - m0), at the deepest point z1_min of the z1 reference, with the
/// penetration d solved from the surface's law (saturated drive included); rest_contact_force(plant) when
/// the reference stays above the surface, the fallback when nothing presses [N].
double task_contact_force(const Config& config);
/// The configuration keys an element of scara_mjcf's model is made from (MuJoCo names the element in its
/// refusals: "Object name = link3"), or "" for a name it does not make.
const char* configuration_keys_of(const std::string& mujoco_object);
/// solref/solimp of the tool-plane pair for the configured surface at a nominal force (> 0) [N].
NativeContact native_contact(const PlantConfig& plant, const SurfaceConfig& surface, double nominal_force_N);

/// The MJCF text. Native contact is linearised at rest_contact_force(plant). Throws std::invalid_argument
/// for a control period or substeps that make no timestep; every other number goes to MuJoCo as it is.
std::string scara_mjcf(const PlantConfig& plant, const SurfaceConfig& surface, double control_period_s,
                       MujocoContact contact);
/// The same, with native contact linearised at the given nominal force [N] (e.g. task_contact_force).
std::string scara_mjcf(const PlantConfig& plant, const SurfaceConfig& surface, double control_period_s,
                       MujocoContact contact, double nominal_force_N);

}  // namespace mrlc
