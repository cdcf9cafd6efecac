// How the MuJoCo engine makes the surface push (plant.mujoco.contact in the configuration).
//
//   hertz   the configured law f1 = max(0, k d^e + lambda d^e d_dot) of contact.h, added to z1 by the passive
//           callback at every stage of MuJoCo's RK4: the same force as the analytic engine's, MuJoCo's own
//           contacts are off. The cross-check against the analytic engine runs in this mode.
//   native  MuJoCo's own soft contact between the tool (a sphere at the end effector) and the plane, frictionless
//           (condim 1), with solref/solimp derived from k, e and lambda at a nominal force (mjcf.h).
//
// The mode is the configuration's (MujocoConfig::Contact, spelled in config_loader.cc); this names it for logs.
#pragma once

#include "mrlc/config.h"

namespace mrlc {

using MujocoContact = MujocoConfig::Contact;

inline const char* to_string(MujocoContact contact) { return contact == MujocoContact::kNative ? "native" : "hertz"; }

}  // namespace mrlc
