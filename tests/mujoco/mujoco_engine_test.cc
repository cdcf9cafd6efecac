// The MuJoCo engine (components/mujoco) against the analytic one (Plant), and against itself: the model text,
// the mass matrix, the cross-check in hertz mode, energy under MuJoCo's RK4, native contact, refusals,
// faults, and the shared passive callback.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mrlc/analysis.h"
#include "mrlc/config.h"
#include "mrlc/config_loader.h"
#include "mrlc/experiment.h"
#include "mrlc/kernels/plant_kernel.h"
#include "mrlc/mujoco/mjcf.h"
#include "mrlc/mujoco/mujoco_engine.h"
#include "mrlc/plant.h"
#include "mrlc/reference_trajectory.h"
#include "mrlc/scara.h"
#include "mrlc/servo.h"
#include "physics_engines.h"

namespace mrlc {
namespace {

// ---- Tolerances, each with its reason.

// The cross-check's targets (issue 22), reached with room to spare: the two engines integrate the same
// equations with the same RK4 tableau (MuJoCo's mj_RungeKutta: k1 from mj_forward, stages at h/2, h/2, h, the
// final update through mj_advance), so they differ only by round-off (MuJoCo's CRB mass matrix and LDL solve
// against the closed form of scara.cc, its quaternion kinematics against cos/sin) and by the point inertias of
// 1e-15 kg m^2 (mjcf.h). Measured over 720 periods: free motion 2.2e-16 rad, the default task in contact
// 2.2e-16 rad and 2.5e-14 N, push and release 2.9e-14 m and 9.1e-13 N (of 710 N), end stops 1.6e-14.
constexpr double kSameTheta = 1e-9;  // [m, rad]
constexpr double kSameForce = 1e-6;  // [N]
// The point inertias: M22 gets 2 I, M23 and M33 I, I = mjMINVAL; plus the round-off of MuJoCo's CRB on entries
// of order 1 (measured: 2.7e-15 in all, of which 2e-15 is M22's inertia).
constexpr double kMassMatrixResidual = 3.0 * mjMINVAL + 1e-15;  // [kg, kg m^2]
// Energy under MuJoCo's RK4 at 20 substeps of Delta: the analytic RK4's bound (tests/core/plant_test.cc).
constexpr double kEnergyDrift = 1e-6;  // relative

const std::string kDefaultFile = std::string(MRLC_SOURCE_DIR) + "/config/seiko_tt3000.yaml";

Config default_config() { return load_config({kDefaultFile}, {}).config; }

std::string num(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

/// Every space-separated token of every attribute value of an XML text, comments left out. (No std::regex:
/// GCC 12 warns inside it under the sanitizers, and warnings are errors.)
std::vector<std::string> attribute_tokens(const std::string& xml) {
  std::string text;
  for (std::size_t at = 0; at < xml.size();) {
    const std::size_t open = xml.find("<!--", at);
    text += xml.substr(at, open == std::string::npos ? std::string::npos : open - at);
    if (open == std::string::npos) break;
    const std::size_t close = xml.find("-->", open);
    at = close == std::string::npos ? xml.size() : close + 3;
  }
  std::vector<std::string> tokens;
  for (std::size_t open = text.find('"'); open != std::string::npos; open = text.find('"', open)) {
    const std::size_t close = text.find('"', open + 1);
    if (close == std::string::npos) break;
    const std::string value = text.substr(open + 1, close - open - 1);
    for (std::size_t start = 0; start < value.size();) {
      const std::size_t end = std::min(value.find(' ', start), value.size());
      if (end > start) tokens.push_back(value.substr(start, end - start));
      start = end + 1;
    }
    open = close + 1;
  }
  return tokens;
}

/// How often the number appears, as %.17g, with or without a minus sign.
int occurrences(const std::vector<std::string>& tokens, double value) {
  const std::string a = num(std::abs(value)), b = "-" + a;
  return static_cast<int>(
      std::count_if(tokens.begin(), tokens.end(), [&](const std::string& t) { return t == a || t == b; }));
}

/// A plant and a surface whose every number is distinct and unround, so that each can be found in the text.
PlantConfig marked_plant() {
  PlantConfig p;
  p.link_mass_kg = Vec3(6.1, 4.2, 2.3);
  p.link2_length_m = 0.351;
  p.link3_length_m = 0.302;
  p.rotor_inertia = Vec3(3.01, 0.401, 0.102);
  p.viscous_friction = Vec3(20.3, 2.04, 1.05);
  p.gravity_mps2 = 9.806;
  p.counterbalance_N = 111.5;
  p.drive_gain = Vec3(1.07, 0.93, 1.11);
  p.effort_limit = Vec3(401.0, 81.0, 41.0);
  p.joint_lower = Vec3(-0.21, 0.011, 0.31);
  p.joint_upper = Vec3(0.11, 2.91, 2.61);
  p.limit_stiffness = Vec3(1.01e6, 1.02e4, 1.03e4);
  p.limit_damping = Vec3(1001.0, 51.0, 52.0);
  p.substeps = 17;
  return p;
}
SurfaceConfig marked_surface() {
  SurfaceConfig s;
  s.height_m = -0.0301;
  s.stiffness = 1.1e4;
  s.exponent = 1.4;
  s.damping = 12.5;
  return s;
}

// ---- Closed-loop and open-loop trials on either engine.

struct Trace {
  std::vector<Vec6> x;
  std::vector<Vec3> f;
};

template <class Engine, class Law>
Trace run(Engine& engine, const Vec6& x0, double height, int steps, Law law) {
  Trace t;
  engine.reset(x0, height);
  t.x.push_back(engine.state());
  t.f.push_back(engine.contact_force());
  for (int j = 0; j < steps; ++j) {
    engine.step(law(j, engine.state()), Vec3::Zero());
    t.x.push_back(engine.state());
    t.f.push_back(engine.contact_force());
  }
  return t;
}

/// The PD servo (44) toward the reference (53) of the task, m = m0: trial 0 of the default experiment.
auto pd_law(const Config& config) {
  return [reference = ReferenceTrajectory(config.task), servo = ServoLaw(config.servo), m0 = config.learning.bias_m0](
             int j, const Vec6& x) { return servo.command(reference.at_step(j).state(), x, m0); };
}

struct Difference {
  double theta = 0.0, force = 0.0;
};
Difference max_difference(const Trace& a, const Trace& b) {
  Difference d;
  for (std::size_t j = 0; j < a.x.size(); ++j) {
    d.theta = std::max(d.theta, (position(a.x[j]) - position(b.x[j])).cwiseAbs().maxCoeff());
    d.force = std::max(d.force, (a.f[j] - b.f[j]).cwiseAbs().maxCoeff());
  }
  return d;
}
double max_force(const Trace& t) {
  double f = 0.0;
  for (const Vec3& v : t.f) f = std::max(f, v[0]);
  return f;
}

// ---- The model text.

TEST(ContactMode, TheConfigurationSpellsBothModes) {
  for (MujocoContact c : {MujocoContact::kHertz, MujocoContact::kNative}) {
    const Config config = load_config({std::string(MRLC_SOURCE_DIR) + "/config/seiko_tt3000.yaml"},
                                      {std::string("plant.mujoco.contact=") + to_string(c)})
                              .config;
    EXPECT_EQ(config.plant.mujoco.contact, c);
  }
  EXPECT_STREQ(to_string(MujocoContact::kHertz), "hertz");
  EXPECT_STREQ(to_string(MujocoContact::kNative), "native");
  EXPECT_THROW(
      load_config({std::string(MRLC_SOURCE_DIR) + "/config/seiko_tt3000.yaml"}, {"plant.mujoco.contact=Hertz"}),
      ConfigError);
}

TEST(Mjcf, EveryConfiguredNumberIsInTheTextOnceAndReadsBackExactly) {
  const PlantConfig p = marked_plant();
  const SurfaceConfig s = marked_surface();
  const double dt = 5.0 / 244.0;
  for (MujocoContact contact : {MujocoContact::kHertz, MujocoContact::kNative}) {
    SCOPED_TRACE(to_string(contact));
    MujocoEngine engine(p, s, dt, contact);  // mujoco compiles it (else it throws)
    const std::vector<std::string> tokens = attribute_tokens(engine.mjcf());
    const std::vector<std::pair<const char*, Vec3>> vectors = {
        {"link_mass_kg", p.link_mass_kg},         {"rotor_inertia", p.rotor_inertia},
        {"viscous_friction", p.viscous_friction}, {"drive_gain", p.drive_gain},
        {"joint_lower", p.joint_lower},           {"joint_upper", p.joint_upper},
        {"limit_stiffness", p.limit_stiffness},   {"limit_damping", p.limit_damping}};
    for (const auto& [name, v] : vectors)
      for (int i = 0; i < 3; ++i) EXPECT_EQ(occurrences(tokens, v[i]), 1) << name << "[" << i << "] = " << num(v[i]);
    for (int i = 0; i < 3; ++i)  // forcerange="-L L": the limit and its negative
      EXPECT_EQ(occurrences(tokens, p.effort_limit[i]), 2) << "effort_limit[" << i << "]";
    const std::vector<std::pair<const char*, double>> scalars = {{"link2_length_m", p.link2_length_m},
                                                                 {"link3_length_m", p.link3_length_m},
                                                                 {"gravity_mps2", p.gravity_mps2},
                                                                 {"counterbalance_N", p.counterbalance_N},
                                                                 {"surface.height_m", s.height_m},
                                                                 {"surface.stiffness", s.stiffness},
                                                                 {"surface.exponent", s.exponent},
                                                                 {"surface.damping", s.damping},
                                                                 {"control period", dt}};
    for (const auto& [name, v] : scalars) EXPECT_EQ(occurrences(tokens, v), 1) << name << " = " << num(v);
    EXPECT_EQ(std::count(tokens.begin(), tokens.end(), std::to_string(p.substeps)), 1) << "substeps";

    // What MuJoCo compiled from it: the same doubles.
    const mjModel* m = engine.model();
    const int carriage = mj_name2id(m, mjOBJ_BODY, "carriage"), elbow = mj_name2id(m, mjOBJ_BODY, "elbow"),
              tool = mj_name2id(m, mjOBJ_BODY, "tool");
    EXPECT_EQ(m->body_mass[carriage], p.link_mass_kg[0]);
    EXPECT_EQ(m->body_mass[elbow], p.link_mass_kg[1]);
    EXPECT_EQ(m->body_mass[tool], p.link_mass_kg[2]);
    EXPECT_EQ(m->body_pos[3 * elbow], p.link2_length_m);
    EXPECT_EQ(m->body_pos[3 * tool], p.link3_length_m);
    EXPECT_EQ(m->opt.gravity[2], -p.gravity_mps2);
    EXPECT_EQ(m->opt.timestep, dt / p.substeps);
    EXPECT_EQ(m->opt.integrator, mjINT_RK4);
    EXPECT_EQ(engine.substeps(), p.substeps);
    EXPECT_EQ(engine.surface_height(), s.height_m);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(m->dof_armature[i], p.rotor_inertia[i]);
      EXPECT_EQ(m->dof_damping[i], p.viscous_friction[i]);
      EXPECT_EQ(m->jnt_range[2 * i], p.joint_lower[i]);
      EXPECT_EQ(m->jnt_range[2 * i + 1], p.joint_upper[i]);
      EXPECT_EQ(m->jnt_limited[i], 0) << "the end stops are the passive callback's, not MuJoCo's limits";
      EXPECT_EQ(m->actuator_gainprm[mjNGAIN * i], p.drive_gain[i]);
      EXPECT_EQ(m->actuator_forcerange[2 * i], -p.effort_limit[i]);
      EXPECT_EQ(m->actuator_forcerange[2 * i + 1], p.effort_limit[i]);
      EXPECT_EQ(m->actuator_ctrllimited[i], 0);
    }
    EXPECT_EQ(m->actuator_biasprm[mjNBIAS * 3], p.counterbalance_N);
    if (contact == MujocoContact::kNative) {
      ASSERT_EQ(m->npair, 1);
      const NativeContact c = native_contact(p, s, rest_contact_force(p));
      EXPECT_EQ(m->pair_solref[0], c.solref[0]);
      EXPECT_EQ(m->pair_solref[1], c.solref[1]);
      EXPECT_EQ(m->pair_dim[0], 1) << "frictionless";
    } else {
      EXPECT_EQ(m->npair, 0);
      EXPECT_TRUE(m->opt.disableflags & mjDSBL_CONTACT);
    }
  }
}

TEST(Mjcf, MassMatrixAndBiasAreThoseOfEquation40) {
  // Catches a link at the wrong place, an inertia that is not a point's, armature on the wrong joint and a
  // counterbalance that is not a constant upward force on z1.
  const PlantConfig p;
  const SurfaceConfig s;
  MujocoEngine engine(p, s, 5.0 / 244.0, MujocoContact::kHertz);
  const mjModel* m = engine.model();
  mjData* d = engine.data();
  const ScaraModel model(p);
  double residual = 0.0, bias_residual = 0.0;
  for (double theta3 = -3.0; theta3 <= 3.0; theta3 += 0.25) {
    const Vec3 theta(-0.02, 1.3, theta3), theta_dot(0.1, -0.7, 1.9);
    for (int i = 0; i < 3; ++i) {
      d->qpos[i] = theta[i];
      d->qvel[i] = theta_dot[i];
      d->ctrl[i] = 0.0;
    }
    mj_forward(m, d);
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> M;
    mj_fullM(m, M.data(), d->qM);
    residual = std::max(residual, (M - model.mass_matrix(theta)).cwiseAbs().maxCoeff());
    // qfrc_bias is gravity and Coriolis; the counterbalance comes in through its actuator.
    const Vec3 bias(d->qfrc_bias[0] - d->qfrc_actuator[0], d->qfrc_bias[1], d->qfrc_bias[2]);
    bias_residual = std::max(bias_residual, (bias - model.bias(theta, theta_dot)).cwiseAbs().maxCoeff());
    EXPECT_EQ(d->qfrc_actuator[0], p.counterbalance_N);
  }
  RecordProperty("mass_matrix_residual", num(residual));
  std::cout << "max |M_mujoco - M_(40)| = " << num(residual) << " (point inertias " << num(mjMINVAL) << ")\n";
  EXPECT_LT(residual, kMassMatrixResidual);
  EXPECT_GT(residual, 0.0) << "the point inertias are there: a zero residual would mean another model";
  EXPECT_LT(bias_residual, 1e-12);
}

TEST(Mjcf, NativeContactWeightIsMujocosOwn) {
  // solref's scale needs MuJoCo's diagApprox of the contact, body_invweight0 of the tool (mjcf.cc computes it
  // from the configuration): the compiled model's must be the same.
  const PlantConfig p;
  const SurfaceConfig s;
  MujocoEngine engine(p, s, 5.0 / 244.0, MujocoContact::kNative);
  const mjModel* m = engine.model();
  const int tool = mj_name2id(m, mjOBJ_BODY, "tool");
  const NativeContact c = native_contact(p, s, rest_contact_force(p));
  EXPECT_NEAR(m->body_invweight0[2 * tool], c.inverse_weight, 1e-12 * c.inverse_weight);
  EXPECT_NEAR(c.inverse_mass, 1.0 / (p.link_mass_kg.sum() + p.rotor_inertia[0]), 1e-16);
  EXPECT_NEAR(c.nominal_force_N, p.link_mass_kg.sum() * p.gravity_mps2 - p.counterbalance_N, 1e-12);
  EXPECT_NEAR(s.stiffness * std::pow(c.penetration_m, s.exponent), c.nominal_force_N, 1e-12);
  EXPECT_NEAR(c.stiffness_N_per_m * c.penetration_m, c.nominal_force_N, 1e-12);
}

TEST(Mjcf, TaskContactForceIsTheRestOfTheServoOnTheSurface) {
  // At the bottom of the default task's z1 reference, 15 mm under the surface: what the counterbalance leaves
  // plus K_p (x_s - d - z1_min), with k d^e equal to it.
  const Config config = default_config();
  const double f = task_contact_force(config);
  const double d = std::pow(f / config.surface.stiffness, 1.0 / config.surface.exponent);
  const double z_min = config.task.z1_start_m - config.task.z1_depth_m;
  const double expected = rest_contact_force(config.plant) + config.servo.kp[0] * (config.surface.height_m - d - z_min);
  EXPECT_NEAR(f, expected, 1e-9);
  EXPECT_GT(f, rest_contact_force(config.plant));
  std::cout << "task_contact_force = " << f << " N at d0 = " << d * 1e3 << " mm\n";
}

// ---- The cross-check against the analytic engine (hertz mode).

TEST(CrossCheck, FreeMotionOfTheDefaultTaskIsTheAnalyticEngines) {
  Config config = default_config();
  config.surface.enabled = false;
  const double dt = config.task.control_period_s();
  Plant analytic(config.plant, config.surface, dt);
  MujocoEngine mujoco(config.plant, config.surface, dt, MujocoContact::kHertz);
  const Vec6 x0 = ReferenceTrajectory(config.task).at_step(0).state();
  const Trace a = run(analytic, x0, config.surface.height_m, config.task.steps, pd_law(config));
  const Trace b = run(mujoco, x0, config.surface.height_m, config.task.steps, pd_law(config));
  const Difference diff = max_difference(a, b);
  RecordProperty("theta_difference", num(diff.theta));
  std::cout << "free motion, " << config.task.steps << " periods: max |theta difference| = " << num(diff.theta) << "\n";
  EXPECT_LT(diff.theta, kSameTheta);
  EXPECT_EQ(diff.force, 0.0);
  EXPECT_EQ(mujoco.fault(), "");
  EXPECT_GT((position(a.x.back()) - position(x0)).norm(), 0.5) << "the arm must have moved";
}

TEST(CrossCheck, TheDefaultTaskPressedIntoTheSurfaceIsTheAnalyticEngines) {
  const Config config = default_config();
  const double dt = config.task.control_period_s();
  Plant analytic(config.plant, config.surface, dt);
  MujocoEngine mujoco(config.plant, config.surface, dt, MujocoContact::kHertz);
  const Vec6 x0 = ReferenceTrajectory(config.task).at_step(0).state();
  const Trace a = run(analytic, x0, config.surface.height_m, config.task.steps, pd_law(config));
  const Trace b = run(mujoco, x0, config.surface.height_m, config.task.steps, pd_law(config));
  const Difference diff = max_difference(a, b);
  RecordProperty("theta_difference", num(diff.theta));
  RecordProperty("force_difference", num(diff.force));
  std::cout << "default task in contact: max |theta difference| = " << num(diff.theta)
            << ", max |force difference| = " << num(diff.force) << " N (peak " << max_force(a) << " N)\n";
  EXPECT_LT(diff.theta, kSameTheta);
  EXPECT_LT(diff.force, kSameForce);
  EXPECT_EQ(mujoco.fault(), "");
  EXPECT_GT(max_force(a), 3.0) << "the trial must press into the surface";
  EXPECT_EQ(a.f.back()[0], 0.0) << "and leave it";
}

TEST(CrossCheck, APushIntoTheSurfaceAndTheReleaseAreTheAnalyticEngines) {
  // Open loop through the saturated drive: from 3 mm above, -1000 u (400 N, the effort limit) for 240 periods,
  // which the Hertz surface carries 12 cm deep, with Hunt-Crossley damping; then 8 N up lifts the arm off.
  Config config = default_config();
  config.surface.damping = 50.0;  // Hunt-Crossley on: its damping term is cross-checked too
  const double dt = config.task.control_period_s();
  Plant analytic(config.plant, config.surface, dt);
  MujocoEngine mujoco(config.plant, config.surface, dt, MujocoContact::kHertz);
  const Vec6 x0 = stack(Vec3(config.surface.height_m + 0.003, 2.0, 1.5), Vec3(0.0, 0.2, -0.3));
  const auto law = [](int j, const Vec6&) { return j < 240 ? Vec3(-1000.0, 0.5, -0.2) : Vec3(8.0, 0.0, 0.0); };
  const Trace a = run(analytic, x0, config.surface.height_m, config.task.steps, law);
  const Trace b = run(mujoco, x0, config.surface.height_m, config.task.steps, law);
  const Difference diff = max_difference(a, b);
  RecordProperty("theta_difference", num(diff.theta));
  RecordProperty("force_difference", num(diff.force));
  std::cout << "push and release: max |theta difference| = " << num(diff.theta)
            << ", max |force difference| = " << num(diff.force) << " N (peak " << max_force(a) << " N)\n";
  EXPECT_LT(diff.theta, kSameTheta);
  EXPECT_LT(diff.force, kSameForce);
  EXPECT_GT(max_force(a), 300.0) << "the push must load the surface with the saturated drive";
  EXPECT_EQ(a.f.back()[0], 0.0) << "the release must lift the arm off";
  EXPECT_EQ(mujoco.fault(), "");
}

TEST(CrossCheck, EndStopsAreTheAnalyticEngines) {
  // The one-sided spring-damper stops through the passive callback: driven into the lower stop of z1 and the
  // upper stop of theta3, then out again.
  Config config = default_config();
  config.surface.enabled = false;
  const double dt = config.task.control_period_s();
  Plant analytic(config.plant, config.surface, dt);
  MujocoEngine mujoco(config.plant, config.surface, dt, MujocoContact::kHertz);
  const Vec6 x0 = stack(Vec3(-0.15, 2.0, 2.4), Vec3::Zero());
  const auto law = [](int j, const Vec6&) { return j < 200 ? Vec3(-300.0, 0.0, 20.0) : Vec3(0.0, 0.0, -10.0); };
  const Trace a = run(analytic, x0, config.surface.height_m, 400, law);
  const Trace b = run(mujoco, x0, config.surface.height_m, 400, law);
  const Difference diff = max_difference(a, b);
  std::cout << "end stops: max |theta difference| = " << num(diff.theta) << "\n";
  double deepest = 0.0, beyond3 = 0.0;
  for (const Vec6& x : a.x) {
    deepest = std::max(deepest, config.plant.joint_lower[0] - x[0]);
    beyond3 = std::max(beyond3, x[2] - config.plant.joint_upper[2]);
  }
  EXPECT_GT(deepest, 1e-5) << "z1 must enter its lower stop";
  EXPECT_GT(beyond3, 1e-4) << "theta3 must enter its upper stop";
  EXPECT_LT(diff.theta, kSameTheta);
}

// ---- Energy under MuJoCo's own RK4.

PlantConfig conservative_plant() {  // as tests/core/plant_test.cc: nothing dissipates, nothing feeds
  PlantConfig plant;
  plant.viscous_friction.setZero();
  plant.joint_lower = Vec3(-10, -10, -10);
  plant.joint_upper = Vec3(10, 10, 10);
  plant.effort_limit = Vec3::Constant(1e9);
  return plant;
}

TEST(Energy, ThePassiveArmConservesEnergyUnderMujocosRk4) {
  const double dt = 5.0 / 244.0;
  SurfaceConfig surface;
  surface.enabled = false;
  const PlantConfig plant = conservative_plant();
  const Plant analytic(plant, surface, dt);  // its energy formula
  MujocoEngine mujoco(plant, surface, dt, MujocoContact::kHertz);
  const_cast<mjModel*>(mujoco.model())->opt.enableflags |= mjENBL_ENERGY;  // the model file leaves it off
  const Vec6 x0 = stack(Vec3(0.0, 2.0, 1.0), Vec3(0.3, 1.5, -2.0));        // rising, swinging
  mujoco.reset(x0, -1.0);
  const double e0 = analytic.energy(x0, -1.0);
  double drift = 0.0, formula = 0.0;
  const int periods = 200;  // 4.1 s
  for (int j = 0; j < periods; ++j) {
    mujoco.step(Vec3::Zero(), Vec3::Zero());
    const double e = analytic.energy(mujoco.state(), -1.0);
    drift = std::max(drift, std::abs(e - e0) / std::abs(e0));
    // MuJoCo's own energy of the same state (mj_forward computes it with the flag on): gravity's potential
    // and 1/2 v' M v, armature included; the counterbalance is an actuator to MuJoCo, its potential -F z1.
    mjData* d = mujoco.data();
    mj_forward(mujoco.model(), d);
    const double counterbalance = -plant.counterbalance_N * mujoco.state()[0];
    formula = std::max(formula, std::abs(d->energy[0] + d->energy[1] + counterbalance - e) / std::abs(e0));
  }
  RecordProperty("relative_energy_drift", num(drift));
  std::cout << "energy drift over " << periods * dt << " s: " << num(drift)
            << " (relative), mj_energy vs Plant::energy " << num(formula) << "\n";
  EXPECT_LT(drift, kEnergyDrift);
  EXPECT_LT(formula, 1e-9);
  EXPECT_GT((velocity(mujoco.state()) - velocity(x0)).norm(), 0.1) << "the motion must exchange energy";
}

TEST(Energy, BouncingOnTheHertzSurfaceConservesEnergy) {
  const double dt = 5.0 / 244.0;
  const SurfaceConfig surface;  // Hertz, no damping
  PlantConfig plant = conservative_plant();
  plant.counterbalance_N = 0.0;  // falls under the full weight
  const Plant analytic(plant, surface, dt);
  MujocoEngine mujoco(plant, surface, dt, MujocoContact::kHertz);
  const double height = -0.03;
  const Vec6 x0 = stack(Vec3(height + 0.01, 2.0, 1.0), Vec3(0.0, 0.5, -0.5));
  mujoco.reset(x0, height);
  const double e0 = analytic.energy(x0, height);
  double worst = 0.0, f_max = 0.0;
  for (int j = 0; j < 200; ++j) {
    mujoco.step(Vec3::Zero(), Vec3::Zero());
    f_max = std::max(f_max, mujoco.contact_force()[0]);
    worst = std::max(worst, std::abs(analytic.energy(mujoco.state(), height) - e0));
  }
  std::cout << "bouncing: energy drift " << num(worst / std::abs(e0)) << " (relative), peak force " << f_max << " N\n";
  EXPECT_GT(f_max, 10.0) << "the test must go through contact";
  EXPECT_LT(worst, kEnergyDrift * std::abs(e0) + 1e-9);
}

// ---- Native contact against the analytic surface.

struct Push {
  int onset = -1;           // first period that ends in contact
  double peak = 0.0;        // [N]
  double rest_force = 0.0;  // [N], at the end
  double rest_depth = 0.0;  // [m], x_s - z1 at the end
};
template <class Engine>
Push push(Engine& engine, const Config& config, double command, int steps) {
  const double height = config.surface.height_m;
  const Vec6 x0 = stack(Vec3(height + 0.002, 2.0, 1.5), Vec3::Zero());
  const Trace t = run(engine, x0, height, steps, [command](int, const Vec6&) { return Vec3(command, 0.0, 0.0); });
  Push p;
  for (std::size_t j = 0; j < t.f.size(); ++j) {
    if (p.onset < 0 && t.f[j][0] > 0.0) p.onset = static_cast<int>(j);
    p.peak = std::max(p.peak, t.f[j][0]);
  }
  p.rest_force = t.f.back()[0];
  p.rest_depth = height - t.x.back()[0];
  return p;
}

TEST(Native, APushIntoTheSurfaceAgainstTheAnalyticEngine) {
  // 2 mm above the surface, at rest, 5 N down for the length of a trial (14.8 s): onset, impact peak, rest.
  const Config config = default_config();
  const double dt = config.task.control_period_s();
  const double command = -5.0;
  const double load = rest_contact_force(config.plant) - config.plant.drive_gain[0] * command;  // at rest [N]
  Plant analytic(config.plant, config.surface, dt);
  MujocoEngine at_rest_load(config.plant, config.surface, dt, MujocoContact::kNative, load);
  MujocoEngine at_default(config.plant, config.surface, dt, MujocoContact::kNative);  // rest_contact_force
  MujocoEngine at_task(config.plant, config.surface, dt, MujocoContact::kNative, task_contact_force(config));
  const int n = config.task.steps;
  const Push a = push(analytic, config, command, n);
  std::cout << "push of " << -command << " N from 2 mm above, " << n << " periods; rest load " << load << " N\n"
            << "engine                     F_nom[N]  onset  peak[N]  rest[N]   rest depth[mm]  linear K[N/m]\n";
  char line[200];
  std::snprintf(line, sizeof line, "analytic (k d^%.1f)              %5d  %7.3f  %7.4f  %9.5f\n",
                config.surface.exponent, a.onset, a.peak, a.rest_force, a.rest_depth * 1e3);
  std::cout << line;
  RecordProperty("analytic", line);
  for (auto* engine : {&at_rest_load, &at_default, &at_task}) {
    const NativeContact c = native_contact(config.plant, config.surface,
                                           engine == &at_rest_load ? load
                                           : engine == &at_default ? rest_contact_force(config.plant)
                                                                   : task_contact_force(config));
    const Push b = push(*engine, config, command, n);
    std::snprintf(line, sizeof line, "native                     %8.3f  %5d  %7.3f  %7.4f  %9.5f       %8.1f\n",
                  c.nominal_force_N, b.onset, b.peak, b.rest_force, b.rest_depth * 1e3, c.stiffness_N_per_m);
    std::cout << line;
    RecordProperty("native_at_" + std::to_string(c.nominal_force_N), line);
    SCOPED_TRACE(line);
    EXPECT_EQ(engine->fault(), "");
    EXPECT_LE(std::abs(b.onset - a.onset), 2) << "contact begins within two periods of the analytic one";
    EXPECT_NEAR(b.rest_force, a.rest_force, 0.1 * a.rest_force) << "at rest the surface carries the same load";
    EXPECT_NEAR(b.rest_force, load, 1e-3 * load);
    // The linear spring of the derivation: at rest the depth is load / K (w ~ 5e-5 of the load is MuJoCo's).
    EXPECT_NEAR(b.rest_depth, load / c.stiffness_N_per_m, 1e-3 * b.rest_depth);
    EXPECT_NEAR(b.peak, a.peak, 0.5 * a.peak) << "the impact's peak is of the analytic one's size";
  }
  // Linearised at the rest load itself, the rest depth is the analytic one.
  const Push b = push(at_rest_load, config, command, n);
  EXPECT_NEAR(b.rest_depth, a.rest_depth, 1e-3 * a.rest_depth);
}

TEST(Native, ALinearSurfaceIsTheHertzEngineUpToMujocosSoftness) {
  // With e = 1 and no damping the configured law is a linear spring, which the native contact reproduces at any
  // nominal force: the two modes differ only by w = d A / (d A + (1 - d) D) ~ 5e-5 of the load that MuJoCo's
  // soft contact carries without penetration (mjcf.cc). Catches a solref off by a factor (mass, d, D).
  Config config = default_config();
  config.surface.exponent = 1.0;
  config.surface.stiffness = 2000.0;  // [N/m]
  const double dt = config.task.control_period_s();
  MujocoEngine hertz(config.plant, config.surface, dt, MujocoContact::kHertz);
  MujocoEngine native(config.plant, config.surface, dt, MujocoContact::kNative);
  const Vec6 x0 = ReferenceTrajectory(config.task).at_step(0).state();
  const Trace a = run(hertz, x0, config.surface.height_m, config.task.steps, pd_law(config));
  const Trace b = run(native, x0, config.surface.height_m, config.task.steps, pd_law(config));
  const Difference diff = max_difference(a, b);
  std::cout << "linear surface, hertz vs native: max |theta difference| = " << num(diff.theta)
            << " m, max |force difference| = " << num(diff.force) << " N (peak " << max_force(a) << " N)\n";
  EXPECT_GT(max_force(a), 3.0);
  EXPECT_LT(diff.force, 1e-3 * max_force(a));
  EXPECT_LT(diff.theta, 1e-6);
}

// ---- Refusals and faults.

TEST(Refusal, ANegativeMassIsRefusedWithMujocosMessage) {
  // m2 sits on the elbow, the static child of the massless link2: MuJoCo finds link2 without mass first.
  PlantConfig plant;
  plant.link_mass_kg[1] = -4.0;
  const SurfaceConfig surface;
  const std::string refusal = mujoco_check(plant, surface, 5.0 / 244.0, MujocoContact::kHertz);
  std::cout << refusal << "\n";
  EXPECT_NE(refusal.find("refuses the model"), std::string::npos) << refusal;
  EXPECT_NE(refusal.find("mass and inertia of moving bodies must be larger than mjMINVAL"), std::string::npos)
      << refusal;  // MuJoCo's words
  EXPECT_NE(refusal.find("link2"), std::string::npos) << refusal;
  try {
    MujocoEngine engine(plant, surface, 5.0 / 244.0, MujocoContact::kHertz);
    ADD_FAILURE() << "a negative mass must be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), refusal);
  }
}

TEST(Refusal, AMasslessCarriageIsRefusedWithMujocosMessage) {
  PlantConfig plant;
  plant.link_mass_kg[0] = 0.0;  // and no rotor can stand in for it: MuJoCo needs the body's own mass
  const std::string refusal = mujoco_check(plant, SurfaceConfig{}, 5.0 / 244.0, MujocoContact::kNative);
  std::cout << refusal << "\n";
  EXPECT_NE(refusal.find("mass and inertia of moving bodies must be larger than mjMINVAL"), std::string::npos)
      << refusal;
  EXPECT_THROW(MujocoEngine(plant, SurfaceConfig{}, 5.0 / 244.0, MujocoContact::kNative), std::runtime_error);
}

TEST(Refusal, ANonFiniteNumberIsRefusedWithMujocosWarning) {
  // MuJoCo reads "inf", and its compiler's own forward pass warns: a model compiled with a warning is refused.
  PlantConfig plant;
  plant.viscous_friction[2] = std::numeric_limits<double>::infinity();
  const std::string refusal = mujoco_check(plant, SurfaceConfig{}, 5.0 / 244.0, MujocoContact::kHertz);
  std::cout << refusal << "\n";
  EXPECT_NE(refusal.find("refuses the model"), std::string::npos) << refusal;
  EXPECT_NE(refusal.find("Nan, Inf or huge value"), std::string::npos) << refusal;
}

TEST(Refusal, NoTimestepIsRefusedBeforeMujoco) {
  PlantConfig plant;
  plant.substeps = 0;
  const std::string refusal = mujoco_check(plant, SurfaceConfig{}, 5.0 / 244.0, MujocoContact::kHertz);
  EXPECT_NE(refusal.find("substeps"), std::string::npos) << refusal;
  EXPECT_THROW(MujocoEngine(plant, SurfaceConfig{}, 5.0 / 244.0, MujocoContact::kHertz), std::invalid_argument);
  EXPECT_EQ(mujoco_check(PlantConfig{}, SurfaceConfig{}, 5.0 / 244.0, MujocoContact::kNative), "");
  EXPECT_EQ(mujoco_check(PlantConfig{}, SurfaceConfig{}, 5.0 / 244.0, MujocoContact::kNative, 6.0), "");
  const std::string no_force = mujoco_check(PlantConfig{}, SurfaceConfig{}, 5.0 / 244.0, MujocoContact::kNative, 0.0);
  EXPECT_NE(no_force.find("nominal force"), std::string::npos) << no_force;
}

TEST(Fault, AHugeEffortIsMujocosBadQacc) {
  PlantConfig plant;
  plant.effort_limit = Vec3::Constant(1e30);  // nothing saturates
  plant.drive_gain[0] = 1e6;
  const double dt = 5.0 / 244.0;
  MujocoEngine engine(plant, SurfaceConfig{}, dt, MujocoContact::kHertz);
  engine.reset(stack(Vec3(0.0, 2.0, 1.5), Vec3::Zero()), -0.03);
  engine.step(Vec3::Zero(), Vec3::Zero());
  EXPECT_EQ(engine.fault(), "");
  engine.step(Vec3(1e6, 0.0, 0.0), Vec3::Zero());  // 1e12 N on 15 kg: |qacc| > mjMAXVAL = 1e10
  std::cout << engine.fault() << "\n";
  EXPECT_NE(engine.fault().find("mjWARN_BADQACC"), std::string::npos) << engine.fault();
  EXPECT_NE(engine.fault().find("control step 1, substep 1 of 20"), std::string::npos) << engine.fault();
  EXPECT_NE(engine.fault().find("QACC"), std::string::npos) << "MuJoCo's own text: " << engine.fault();
  const std::string first = engine.fault();
  engine.step(Vec3::Zero(), Vec3::Zero());
  EXPECT_EQ(engine.fault(), first) << "the first fault stays until reset";
  engine.reset(stack(Vec3(0.0, 2.0, 1.5), Vec3::Zero()), -0.03);
  EXPECT_EQ(engine.fault(), "");
  engine.step(Vec3::Zero(), Vec3::Zero());
  EXPECT_EQ(engine.fault(), "") << "after reset the engine runs again";
}

TEST(Fault, AHugeOrNotANumberCommandIsMujocosBadCtrl) {
  // MuJoCo takes |ctrl| > mjMAXVAL = 1e10 for a bad number, like NaN: zeroes the controls and warns.
  MujocoEngine engine(PlantConfig{}, SurfaceConfig{}, 5.0 / 244.0, MujocoContact::kNative);
  for (const Vec3& command : {Vec3(1e20, 0.0, 0.0), Vec3(0.0, std::nan(""), 0.0)}) {
    engine.reset(stack(Vec3(0.0, 2.0, 1.5), Vec3::Zero()), -0.03);
    engine.step(command, Vec3::Zero());
    std::cout << engine.fault() << "\n";
    EXPECT_NE(engine.fault().find("mjWARN_BADCTRL"), std::string::npos) << engine.fault();
    EXPECT_NE(engine.fault().find("control step 0, substep 1 of 20"), std::string::npos) << engine.fault();
  }
  engine.reset(stack(Vec3(0.0, 2.0, 1.5), Vec3::Zero()), -0.03);
  engine.step(Vec3::Zero(), Vec3(0.0, 0.0, std::nan("")));  // the fluctuation goes the same way
  EXPECT_NE(engine.fault().find("mjWARN_BADCTRL"), std::string::npos) << engine.fault();
}

TEST(Fault, AnAbsurdStiffnessDivergesWithinOnePeriodAndTheStateCheckCatchesIt) {
  // One mj_step per period, falling at 200 m/s onto a surface of the largest stiffness: RK4's first stage is
  // above the surface (MuJoCo's qacc check passes), its later stages are 2 m deep, where k d^e overflows.
  // MuJoCo checks qpos and qvel only at the start of the next mj_step: the state the period ends in is inf.
  PlantConfig plant;
  plant.substeps = 1;
  SurfaceConfig surface;
  surface.stiffness = std::numeric_limits<double>::max();
  MujocoEngine engine(plant, surface, 5.0 / 244.0, MujocoContact::kHertz);
  engine.reset(stack(Vec3(-0.03 + 1e-4, 2.0, 1.5), Vec3(-200.0, 0.0, 0.0)), -0.03);
  engine.step(Vec3::Zero(), Vec3::Zero());
  std::cout << engine.fault() << "\n";
  EXPECT_FALSE(engine.state().allFinite());
  EXPECT_NE(engine.fault().find("not finite after control step 0"), std::string::npos) << engine.fault();
}

// ---- The shared passive callback.

int foreign_calls = 0;
void foreign_passive(const mjModel*, mjData*) { ++foreign_calls; }

TEST(Callbacks, SeveralEnginesShareTheGlobalCallbackAndGiveItBack) {
  ASSERT_EQ(mjcb_passive, nullptr);
  mjcb_passive = &foreign_passive;  // someone else's, installed before any engine
  const Config config = default_config();
  const double dt = config.task.control_period_s();
  const Vec6 x0 = ReferenceTrajectory(config.task).at_step(0).state();
  // Alone: each engine's trial.
  Trace alone_a, alone_b;
  {
    MujocoEngine a(config.plant, config.surface, dt, MujocoContact::kHertz);
    alone_a = run(a, x0, -0.03, 300, pd_law(config));
  }
  EXPECT_EQ(mjcb_passive, &foreign_passive) << "the last engine gives the callback back";
  SurfaceConfig higher = config.surface;
  higher.stiffness = 3e4;
  {
    MujocoEngine b(config.plant, higher, dt, MujocoContact::kHertz);
    alone_b = run(b, x0, -0.02, 300, pd_law(config));
  }
  // Together, stepped in turn, then each on its own thread at once, one engine destroyed in between.
  auto a = std::make_unique<MujocoEngine>(config.plant, config.surface, dt, MujocoContact::kHertz);
  MujocoEngine b(config.plant, higher, dt, MujocoContact::kHertz);
  a->reset(x0, -0.03);
  b.reset(x0, -0.02);
  const auto law = pd_law(config);
  for (int j = 0; j < 300; ++j) {
    a->step(law(j, a->state()), Vec3::Zero());
    b.step(law(j, b.state()), Vec3::Zero());
    ASSERT_EQ(a->state(), alone_a.x[j + 1]) << "step " << j;
    ASSERT_EQ(b.state(), alone_b.x[j + 1]) << "step " << j;
  }
  Trace threaded_a, threaded_b;
  std::thread ta([&] { threaded_a = run(*a, x0, -0.03, 300, pd_law(config)); });
  std::thread tb([&] { threaded_b = run(b, x0, -0.02, 300, pd_law(config)); });
  ta.join();
  tb.join();
  EXPECT_EQ(max_difference(threaded_a, alone_a).theta, 0.0);
  EXPECT_EQ(max_difference(threaded_b, alone_b).theta, 0.0);
  a.reset();
  EXPECT_EQ(max_difference(run(b, x0, -0.02, 300, pd_law(config)), alone_b).theta, 0.0);
  // A model that is not an engine's goes to the callback that was there before.
  foreign_calls = 0;
  mjData* d = b.data();
  mj_forward(b.model(), d);  // an engine's model, outside its step: found in the registry
  EXPECT_EQ(foreign_calls, 0);
  char error[500] = "";
  mjModel* other = nullptr;
  {
    const std::string xml =
        "<mujoco><worldbody><body><joint type='slide'/><geom size='0.1'/></body></worldbody></mujoco>";
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    ASSERT_EQ(mj_makeEmptyFileVFS(vfs.get(), "other.xml", static_cast<int>(xml.size())), 0);
    std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[mj_findFileVFS(vfs.get(), "other.xml")]));
    other = mj_loadXML("other.xml", vfs.get(), error, sizeof error);
    mj_deleteVFS(vfs.get());
  }
  ASSERT_NE(other, nullptr) << error;
  mjData* other_data = mj_makeData(other);
  const int before = foreign_calls;
  mj_forward(other, other_data);
  EXPECT_GT(foreign_calls, before) << "a foreign model's passive forces are its own callback's";
  mj_deleteData(other_data);
  mj_deleteModel(other);
  mjcb_passive = nullptr;
}

TEST(Version, IsTheLibrarysOwn) {
  EXPECT_EQ(mujoco_version(), mj_versionString());
  EXPECT_FALSE(mujoco_version().empty());
}

}  // namespace
}  // namespace mrlc

namespace mrlc {
namespace {

TEST(PhysicsEngines, PlantEngineChoosesTheEngineAndARefusalNamesTheKeyAndMuJoCosMessage) {
  Config config = load_config({kDefaultFile}, {"plant.engine=mujoco"}).config;
  EXPECT_STREQ(make_physics_engine(config)->name(), "mujoco");
  EXPECT_NE(physics_engine_model(config).find("<mujoco model=\"seiko_tt3000\">"), std::string::npos);
  EXPECT_STREQ(make_physics_engine(load_config({kDefaultFile}, {}).config)->name(), "analytic");
  EXPECT_EQ(physics_engine_model(load_config({kDefaultFile}, {}).config), "");
  config.plant.link_mass_kg[2] = 1e-20;  // our loader takes it (> 0); MuJoCo does not (mjMINVAL)
  const std::string refused = check_physics_engine(config);
  EXPECT_NE(refused.find("plant.engine: mujoco"), std::string::npos) << refused;
  EXPECT_NE(refused.find("mjMINVAL"), std::string::npos) << refused;
  EXPECT_NE(refused.find("plant.link_mass_kg[3]"), std::string::npos) << refused;
  EXPECT_EQ(refused.find('\n'), std::string::npos) << refused;
}

TEST(PhysicsEngines, AKernelCopyRunsOnFromTheSameMujocoState) {
  const Config config = load_config({kDefaultFile}, {"plant.engine=mujoco", "plant.mujoco.contact=native"}).config;
  PlantKernel original(config, make_physics_engine(config));
  original.start(0, static_cast<std::uint32_t>(original.steps()));
  for (int j = 0; j < 200; ++j) original.step(Vec3(-20.0, 1.0, -1.0));
  PlantKernel copy(original);
  for (int j = 0; j < 100; ++j) {
    const PlantOutput& a = original.step(Vec3(-20.0, 1.0, -1.0));
    const PlantOutput& b = copy.step(Vec3(-20.0, 1.0, -1.0));
    ASSERT_EQ(a.true_state, b.true_state) << "step " << a.step;
    ASSERT_EQ(a.force_true, b.force_true) << "step " << a.step;
  }
}

}  // namespace
}  // namespace mrlc

namespace mrlc {
namespace {

TEST(PhysicsEngines, TheCheckBeforeTrialsLineariseThePlantThatRuns) {
  // hertz is the analytic plant to rounding: the same prediction. native is another contact than the
  // learner's model has: on stiff-surface the model-based law stalls there (joint 1 x1.07 in 50 trials,
  // components/mujoco/README.md), and the check must say so before trial 0.
  const auto check = [](const std::vector<std::string>& sets) {
    const Config config =
        load_config({kDefaultFile, std::string(MRLC_SOURCE_DIR) + "/config/scenarios/stiff-surface.yaml"}, sets).config;
    return check_before_trials(config, make_physics_engine(nominal(config)));
  };
  const ConvergenceAnalysis analytic = check({"learning.law=model_based"});
  const ConvergenceAnalysis hertz = check({"learning.law=model_based", "plant.engine=mujoco"});
  const ConvergenceAnalysis native =
      check({"learning.law=model_based", "plant.engine=mujoco", "plant.mujoco.contact=native"});
  EXPECT_TRUE(analytic.converges) << analytic.verdict;
  EXPECT_TRUE(hertz.converges) << hertz.verdict;
  EXPECT_NEAR(hertz.lifted_spectral_radius, analytic.lifted_spectral_radius, 1e-6 * analytic.lifted_spectral_radius);
  EXPECT_FALSE(native.converges) << native.verdict;
  EXPECT_GT(native.peak_growth, 10.0) << native.verdict;
}

}  // namespace
}  // namespace mrlc
