// How the MuJoCo engine makes the surface push (plant.mujoco.contact in the configuration).
//
//   hertz   the configured law f1 = max(0, k d^e + lambda d^e d_dot) of contact.h, added to z1 by the passive
//           callback at every stage of MuJoCo's RK4: the same force as the analytic engine's, MuJoCo's own
//           contacts are off. The cross-check against the analytic engine runs in this mode.
//   native  MuJoCo's own soft contact between the tool (a sphere at the end effector) and the plane, frictionless
//           (condim 1), with solref/solimp derived from k, e and lambda at a nominal force (mjcf.h).
//
// Header only and free of MuJoCo, so that the configuration loader can name the modes without linking it.
#pragma once

#include <optional>
#include <string_view>

namespace mrlc {

enum class MujocoContact { kHertz, kNative };

/// "hertz" or "native": the configuration's spelling.
inline const char* to_string(MujocoContact contact) { return contact == MujocoContact::kNative ? "native" : "hertz"; }

/// The mode of a configuration's spelling, or nothing for any other text.
inline std::optional<MujocoContact> mujoco_contact_from_string(std::string_view text) {
  if (text == "hertz") return MujocoContact::kHertz;
  if (text == "native") return MujocoContact::kNative;
  return std::nullopt;
}

}  // namespace mrlc
