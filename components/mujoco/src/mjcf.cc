#include "mrlc/mujoco/mjcf.h"

#include <mujoco/mujoco.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "mrlc/scara.h"

namespace mrlc {
namespace {

/// The smallest principal inertia MuJoCo accepts for a moving body [kg m^2] (user_model.cc: < mjMINVAL refused).
constexpr double kPointInertia = mjMINVAL;

/// A number with all its digits: it reads back as the same double.
std::string num(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

std::string vec(const Vec3& v) { return num(v[0]) + " " + num(v[1]) + " " + num(v[2]); }

std::string point_inertial(double mass) {
  const std::string i = num(kPointInertia);
  return "<inertial pos=\"0 0 0\" mass=\"" + num(mass) + "\" diaginertia=\"" + i + " " + i + " " + i + "\"/>";
}

std::string joint(const char* name, const char* type, const PlantConfig& plant, int i) {
  return std::string("<joint name=\"") + name + "\" type=\"" + type +
         "\" pos=\"0 0 0\" axis=\"0 0 1\" limited=\"false\" range=\"" + num(plant.joint_lower[i]) + " " +
         num(plant.joint_upper[i]) + "\" armature=\"" + num(plant.rotor_inertia[i]) + "\" damping=\"" +
         num(plant.viscous_friction[i]) + "\"/>";
}

std::string drive(const char* joint_name, const PlantConfig& plant, int i) {
  return std::string("<general name=\"drive_") + joint_name + "\" joint=\"" + joint_name +
         "\" gaintype=\"fixed\" gainprm=\"" + num(plant.drive_gain[i]) +
         "\" biastype=\"none\" ctrllimited=\"false\" forcelimited=\"true\" forcerange=\"" +
         num(-plant.effort_limit[i]) + " " + num(plant.effort_limit[i]) + "\"/>";
}

}  // namespace

double rest_contact_force(const PlantConfig& plant) {
  const double deficit = plant.link_mass_kg.sum() * plant.gravity_mps2 - plant.counterbalance_N;
  return deficit > 0.0 ? deficit : kFallbackNominalForce_N;
}

double task_contact_force(const Config& config) {
  const PlantConfig& plant = config.plant;
  const SurfaceConfig& surface = config.surface;
  const double deficit = plant.link_mass_kg.sum() * plant.gravity_mps2 - plant.counterbalance_N;
  const double z_min = config.task.z1_start_m - config.task.z1_depth_m;
  if (!surface.enabled || z_min >= surface.height_m) return rest_contact_force(plant);
  const ScaraModel model(plant);
  // The load on the surface at rest at penetration d: what gravity leaves minus the (saturated) drive effort of
  // u = K_p (z1_min - z1) + m0 with z1 = x_s - d. It falls with d while k d^e rises: one root, bisected.
  const auto load = [&](double d) {
    const double u = config.servo.kp[0] * (z_min - (surface.height_m - d)) + config.learning.bias_m0[0];
    return deficit - model.effort(Vec3(u, 0.0, 0.0))[0];
  };
  if (load(0.0) <= 0.0) return kFallbackNominalForce_N;
  double lo = 0.0, hi = std::pow(load(0.0) / surface.stiffness, 1.0 / surface.exponent);
  for (int i = 0; i < 200 && lo < hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (surface.stiffness * std::pow(mid, surface.exponent) < load(mid) ? lo : hi) = mid;
  }
  return load(0.5 * (lo + hi));
}

NativeContact native_contact(const PlantConfig& plant, const SurfaceConfig& surface, double nominal_force_N) {
  if (!(nominal_force_N > 0.0) || !std::isfinite(nominal_force_N))
    throw std::invalid_argument("the native contact's nominal force must be positive and finite, not " +
                                num(nominal_force_N));
  NativeContact c;
  c.nominal_force_N = nominal_force_N;
  c.penetration_m = std::pow(nominal_force_N / surface.stiffness, 1.0 / surface.exponent);
  c.stiffness_N_per_m = nominal_force_N / c.penetration_m;
  c.damping_Ns_per_m = surface.damping * std::pow(c.penetration_m, surface.exponent);
  c.impedance = kNativeImpedance;
  // The mass matrix MuJoCo builds at qpos0 = 0 (arm stretched along x), point inertias included.
  Mat3 M = ScaraModel(plant).mass_matrix(Vec3::Zero());
  M(1, 1) += 2.0 * kPointInertia;
  M(1, 2) += kPointInertia;
  M(2, 1) += kPointInertia;
  M(2, 2) += kPointInertia;
  c.inverse_mass = 1.0 / M(0, 0);
  // body_invweight0 of the tool (mj_setConst): the mean of the translational diagonal of J M^-1 J' at the
  // tool's centre of mass (a2 + a3, 0, z1), J its 3 x 3 translational Jacobian.
  Mat3 J = Mat3::Zero();
  J(1, 1) = plant.link2_length_m + plant.link3_length_m;
  J(1, 2) = plant.link3_length_m;
  J(2, 0) = 1.0;
  c.inverse_weight = (J * M.inverse() * J.transpose()).trace() / 3.0;
  // MuJoCo's soft contact with impedance d and regulariser R = (1 - d) / d D gives, for one frictionless contact,
  // f = (aref - a0) / (A + R) with aref = B' p_dot + K' d p, K' = -solref[0] / d^2, B' = -solref[1] / d: so
  // -solref = (K, B) (d A + (1 - d) D) makes f = K p + B p_dot + w load, w = d A / (d A + (1 - d) D) ~ 5e-5.
  const double scale = c.impedance * c.inverse_mass + (1.0 - c.impedance) * c.inverse_weight;
  c.solref[0] = -c.stiffness_N_per_m * scale;
  c.solref[1] = c.damping_Ns_per_m > 0.0 ? -c.damping_Ns_per_m * scale : 0.0;  // 0, not -0, without damping
  const double solimp[5] = {c.impedance, c.impedance, 0.001, 0.5, 2.0};        // flat: width, midpoint, power unused
  std::copy(solimp, solimp + 5, c.solimp);
  return c;
}

std::string scara_mjcf(const PlantConfig& plant, const SurfaceConfig& surface, double control_period_s,
                       MujocoContact contact) {
  return scara_mjcf(plant, surface, control_period_s, contact, rest_contact_force(plant));
}

std::string scara_mjcf(const PlantConfig& plant, const SurfaceConfig& surface, double control_period_s,
                       MujocoContact contact, double nominal_force_N) {
  if (!(control_period_s > 0.0) || !std::isfinite(control_period_s))
    throw std::invalid_argument("the control period must be positive and finite, not " + num(control_period_s));
  if (plant.substeps < 1)
    throw std::invalid_argument("plant.substeps must be at least 1, not " + std::to_string(plant.substeps));
  const bool native = contact == MujocoContact::kNative;
  const bool touch = native && surface.enabled;
  const std::string tool_radius = num(kToolRadius_m);

  std::string x;
  x += "<mujoco model=\"seiko_tt3000\">\n";
  x += "  <!-- mrlc::scara_mjcf: the SCARA arm (38)-(40) of the configuration; contact ";
  x += to_string(contact);
  x += " (components/mujoco/README.md) -->\n";
  x += "  <compiler angle=\"radian\" coordinate=\"local\" inertiafromgeom=\"false\" autolimits=\"false\"/>\n";
  x += "  <option timestep=\"" + num(control_period_s / plant.substeps) + "\" gravity=\"0 0 " +
       num(-plant.gravity_mps2) + "\" integrator=\"RK4\">\n";
  // hertz: the surface is the passive callback's; no collision detection, no constraint solver.
  x += native ? "    <flag energy=\"disable\"/>\n"
              : "    <flag contact=\"disable\" constraint=\"disable\" energy=\"disable\"/>\n";
  x += "  </option>\n";
  x += "  <custom>\n";
  x += "    <numeric name=\"mrlc_control_period_s\" size=\"1\" data=\"" + num(control_period_s) + "\"/>\n";
  x += "    <numeric name=\"mrlc_substeps\" size=\"1\" data=\"" + std::to_string(plant.substeps) + "\"/>\n";
  x += "    <numeric name=\"mrlc_end_stop_stiffness\" size=\"3\" data=\"" + vec(plant.limit_stiffness) + "\"/>\n";
  x += "    <numeric name=\"mrlc_end_stop_damping\" size=\"3\" data=\"" + vec(plant.limit_damping) + "\"/>\n";
  x += "    <!-- enabled, k [N/m^e], e, lambda [N s/m^(e+1)] -->\n";
  x += std::string("    <numeric name=\"mrlc_surface\" size=\"4\" data=\"") + (surface.enabled ? "1" : "0") + " " +
       num(surface.stiffness) + " " + num(surface.exponent) + " " + num(surface.damping) + "\"/>\n";
  x += std::string("    <text name=\"mrlc_contact\" data=\"") + to_string(contact) + "\"/>\n";
  if (native) {
    const NativeContact c = native_contact(plant, surface, nominal_force_N);
    x += "    <!-- F_nom [N], d0 [m], K [N/m], B [N s/m], d, A, D [1/kg]: how solref, solimp were derived -->\n";
    x += "    <numeric name=\"mrlc_native_contact\" size=\"7\" data=\"" + num(c.nominal_force_N) + " " +
         num(c.penetration_m) + " " + num(c.stiffness_N_per_m) + " " + num(c.damping_Ns_per_m) + " " +
         num(c.impedance) + " " + num(c.inverse_mass) + " " + num(c.inverse_weight) + "\"/>\n";
  }
  x += "  </custom>\n";
  x += "  <worldbody>\n";
  x += "    <geom name=\"surface\" type=\"plane\" pos=\"0 0 " + num(surface.height_m) +
       "\" size=\"0 0 0.05\" contype=\"0\" conaffinity=\"0\" rgba=\"0.6 0.6 0.65 1\"/>\n";
  x += "    <body name=\"carriage\" pos=\"0 0 0\">\n";
  x += "      " + joint("z1", "slide", plant, 0) + "\n";
  x += "      " + point_inertial(plant.link_mass_kg[0]) + "\n";
  x += "      <body name=\"link2\" pos=\"0 0 0\">\n";
  x += "        " + joint("theta2", "hinge", plant, 1) + "\n";
  x += "        <body name=\"elbow\" pos=\"" + num(plant.link2_length_m) + " 0 0\">\n";
  x += "          " + point_inertial(plant.link_mass_kg[1]) + "\n";
  x += "          <body name=\"link3\" pos=\"0 0 0\">\n";
  x += "            " + joint("theta3", "hinge", plant, 2) + "\n";
  x += "            <body name=\"tool\" pos=\"" + num(plant.link3_length_m) + " 0 0\">\n";
  x += "              " + point_inertial(plant.link_mass_kg[2]) + "\n";
  x += "              <geom name=\"tool\" type=\"sphere\" size=\"" + tool_radius + "\" pos=\"0 0 " + tool_radius +
       "\" contype=\"0\" conaffinity=\"0\" rgba=\"0.8 0.3 0.2 1\"/>\n";
  x += "            </body>\n          </body>\n        </body>\n      </body>\n    </body>\n";
  x += "  </worldbody>\n";
  if (touch) {
    const NativeContact c = native_contact(plant, surface, nominal_force_N);
    x += "  <contact>\n";
    x += "    <pair geom1=\"surface\" geom2=\"tool\" condim=\"1\" margin=\"0\" gap=\"0\" solref=\"" + num(c.solref[0]) +
         " " + num(c.solref[1]) + "\" solimp=\"" + num(c.solimp[0]) + " " + num(c.solimp[1]) + " " + num(c.solimp[2]) +
         " " + num(c.solimp[3]) + " " + num(c.solimp[4]) + "\"/>\n";
    x += "  </contact>\n";
  }
  x += "  <actuator>\n";
  x += "    " + drive("z1", plant, 0) + "\n";
  x += "    " + drive("theta2", plant, 1) + "\n";
  x += "    " + drive("theta3", plant, 2) + "\n";
  x += "    <general name=\"counterbalance\" joint=\"z1\" gaintype=\"fixed\" gainprm=\"0\" biastype=\"affine\" "
       "biasprm=\"" +
       num(plant.counterbalance_N) + " 0 0\" ctrllimited=\"false\" forcelimited=\"false\"/>\n";
  x += "  </actuator>\n";
  x += "</mujoco>\n";
  return x;
}

const char* configuration_keys_of(const std::string& mujoco_object) {
  static const std::pair<const char*, const char*> kSources[] = {
      {"carriage", "plant.link_mass_kg[1]"},
      {"link2", "plant.link_mass_kg[2..3], plant.link2_length_m"},
      {"elbow", "plant.link_mass_kg[2], plant.link2_length_m"},
      {"link3", "plant.link_mass_kg[3], plant.link3_length_m"},
      {"tool", "plant.link_mass_kg[3], plant.link3_length_m"},
      {"z1", "plant.rotor_inertia[1], plant.viscous_friction[1], plant.joint_lower/upper[1]"},
      {"theta2", "plant.rotor_inertia[2], plant.viscous_friction[2], plant.joint_lower/upper[2]"},
      {"theta3", "plant.rotor_inertia[3], plant.viscous_friction[3], plant.joint_lower/upper[3]"},
      {"surface", "surface.height_m, surface.stiffness, surface.exponent, surface.damping"},
      {"drive_z1", "plant.drive_gain[1], plant.effort_limit[1]"},
      {"drive_theta2", "plant.drive_gain[2], plant.effort_limit[2]"},
      {"drive_theta3", "plant.drive_gain[3], plant.effort_limit[3]"},
      {"counterbalance", "plant.counterbalance_N"},
  };
  for (const auto& [name, keys] : kSources)
    if (mujoco_object == name) return keys;
  return "";
}

}  // namespace mrlc
