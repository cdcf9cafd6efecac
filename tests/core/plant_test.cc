// Physics of the plant: the SCARA model (38)-(40), the surface contact, and their integration.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "mrlc/config.h"
#include "mrlc/contact.h"
#include "mrlc/plant.h"
#include "mrlc/scara.h"

namespace mrlc {
namespace {

// Round-off of a few multiply-adds on numbers of order 1.
constexpr double kRoundOff = 1e-12;

/// A plant with nothing that dissipates or feeds energy: no friction, no surface damping, no counterbalance
/// or end stops in reach.
PlantConfig conservative_plant() {
  PlantConfig plant;
  plant.viscous_friction.setZero();
  plant.joint_lower = Vec3(-10, -10, -10);
  plant.joint_upper = Vec3(10, 10, 10);
  plant.effort_limit = Vec3::Constant(1e9);
  return plant;
}

TEST(ScaraModel, MassMatrixIsSymmetricPositiveDefiniteOverTheWorkspace) {
  const ScaraModel model(PlantConfig{});
  for (double theta3 = -M_PI; theta3 <= M_PI; theta3 += M_PI / 36) {
    const Mat3 M = model.mass_matrix(Vec3(0.0, 1.0, theta3));
    EXPECT_EQ((M - M.transpose()).norm(), 0.0) << "theta3 = " << theta3;
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << "theta3 = " << theta3;
  }
}

TEST(ScaraModel, MassMatrixMatchesEquation40) {
  PlantConfig config;
  config.rotor_inertia.setZero();
  const ScaraModel model(config);
  const double m1 = config.link_mass_kg[0], m2 = config.link_mass_kg[1], m3 = config.link_mass_kg[2];
  const double a2 = config.link2_length_m, a3 = config.link3_length_m;
  // Stretched out (theta3 = 0) the elbow and shoulder inertias are those of point masses at a2 and a2 + a3.
  const Mat3 straight = model.mass_matrix(Vec3(0, 0.3, 0.0));
  EXPECT_NEAR(straight(0, 0), m1 + m2 + m3, kRoundOff);
  EXPECT_NEAR(straight(1, 1), m2 * a2 * a2 + m3 * (a2 + a3) * (a2 + a3), kRoundOff);
  EXPECT_NEAR(straight(1, 2), m3 * a3 * (a2 + a3), kRoundOff);
  EXPECT_NEAR(straight(2, 2), m3 * a3 * a3, kRoundOff);
  EXPECT_EQ(straight(0, 1), 0.0);
  EXPECT_EQ(straight(0, 2), 0.0);
}

TEST(ScaraModel, RotorInertiaAddsToTheDiagonalOnly) {
  PlantConfig bare;
  bare.rotor_inertia.setZero();
  const PlantConfig with_rotor;
  const Vec3 theta(0.01, 2.0, 1.5);
  const Mat3 difference = ScaraModel(with_rotor).mass_matrix(theta) - ScaraModel(bare).mass_matrix(theta);
  EXPECT_LT((difference - Mat3(with_rotor.rotor_inertia.asDiagonal())).norm(), kRoundOff);
}

TEST(ScaraModel, EffortSaturatesAtTheLimits) {
  const PlantConfig config;
  const ScaraModel model(config);
  const Vec3 tau = model.effort(Vec3(1e6, -1e6, 1.0));
  EXPECT_EQ(tau[0], config.effort_limit[0]);
  EXPECT_EQ(tau[1], -config.effort_limit[1]);
  EXPECT_EQ(tau[2], config.drive_gain[2] * 1.0);
}

TEST(ScaraModel, EndStopsPushBackOnlyBeyondTheLimits) {
  const PlantConfig config;
  const ScaraModel model(config);
  EXPECT_EQ(model.joint_limit_effort(Vec3(0.0, 1.0, 1.0), Vec3(5, 5, 5)), Vec3::Zero());
  const Vec3 below = config.joint_lower - Vec3::Constant(1e-3);
  const Vec3 tau = model.joint_limit_effort(below, Vec3::Zero());
  EXPECT_TRUE((tau.array() > 0.0).all()) << tau.transpose();
  // Leaving the stop fast: the damper would pull, the stop does not.
  EXPECT_EQ(model.joint_limit_effort(below, Vec3::Constant(100.0)), Vec3::Zero());
}

TEST(ScaraModel, UpperEndStopsPushBackDownWithSpringAndDamper) {
  // Catches an upper stop that pushes the wrong way (outwards) or with the lower stop's damper sign: beyond
  // the upper limit the effort is -(k (theta - upper) + c theta_dot), clamped so that it never pulls outwards.
  const PlantConfig config;
  const ScaraModel model(config);
  const Vec3 beyond(2e-4, 1e-3, 3e-3);  // distinct per joint, so that a joint mix-up shows
  const Vec3 above = config.joint_upper + beyond;
  for (const Vec3& rate : {Vec3(0.0, 0.0, 0.0), Vec3(0.05, 0.1, 0.2), Vec3(-0.01, -0.02, -0.05)}) {
    const Vec3 tau = model.joint_limit_effort(above, rate);
    for (int i = 0; i < 3; ++i) {
      const double push =
          config.limit_stiffness[i] * (above[i] - config.joint_upper[i]) + config.limit_damping[i] * rate[i];
      ASSERT_GT(push, 0.0) << "the case must be inside the stop, moving slowly";
      EXPECT_LT(tau[i], 0.0) << "joint " << i + 1 << ": the upper stop must push back down";
      EXPECT_NEAR(tau[i], -push, kRoundOff * push) << "joint " << i + 1 << ", rate " << rate.transpose();
    }
  }
  // Leaving the upper stop fast (downwards): the damper would pull up, the stop does not.
  EXPECT_EQ(model.joint_limit_effort(above, Vec3::Constant(-100.0)), Vec3::Zero());
  // One joint below, one above, one inside: each joint gets its own stop only.
  const Vec3 mixed(config.joint_lower[0] - 1e-3, config.joint_upper[1] + 1e-3, 1.0);
  const Vec3 tau = model.joint_limit_effort(mixed, Vec3::Zero());
  EXPECT_NEAR(tau[0], config.limit_stiffness[0] * (config.joint_lower[0] - mixed[0]), kRoundOff * 1e3);
  EXPECT_NEAR(tau[1], -config.limit_stiffness[1] * (mixed[1] - config.joint_upper[1]), kRoundOff * 10);
  EXPECT_EQ(tau[2], 0.0);
}

TEST(Contact, StaticForceFollowsTheStiffnessLawAndVanishesAboveTheSurface) {
  SurfaceConfig config;
  config.stiffness = 1e4;
  config.exponent = 1.5;
  const ContactSurface surface(config);
  const double height = -0.03;
  EXPECT_EQ(surface.force(Vec3(height + 1e-6, 0, 0), Vec3::Zero(), height), Vec3::Zero());
  for (double d : {1e-5, 1e-3, 5e-3, 1e-2}) {
    const Vec3 f = surface.force(Vec3(height - d, 2.0, 1.0), Vec3::Zero(), height);
    EXPECT_NEAR(f[0], config.stiffness * std::pow(d, 1.5), kRoundOff * (1 + f[0]));
    EXPECT_EQ(f[1], 0.0);  // frictionless ball: f = [f1, 0, 0]
    EXPECT_EQ(f[2], 0.0);
  }
}

TEST(Contact, DampingNeverPulls) {
  SurfaceConfig config;
  config.damping = 1e4;
  const ContactSurface surface(config);
  const double height = -0.03;
  for (double d : {1e-4, 1e-3, 1e-2})
    for (double rising : {0.0, 0.01, 0.1, 1.0, 10.0}) {
      const Vec3 f = surface.force(Vec3(height - d, 0, 0), Vec3(rising, 0, 0), height);
      EXPECT_GE(f[0], 0.0) << "d = " << d << ", z_dot = " << rising;
    }
  // Pressing in, damping adds to the elastic force.
  EXPECT_GT(surface.force(Vec3(height - 1e-3, 0, 0), Vec3(-0.1, 0, 0), height)[0],
            surface.force(Vec3(height - 1e-3, 0, 0), Vec3::Zero(), height)[0]);
}

TEST(Contact, DampingForceIsHuntCrossley) {
  // f1 = max(0, k d^e + lambda d^e d_dot), d = x_s - z1, d_dot = -z1_dot (contact.h). Catches a damping term
  // without its d^e factor (lambda d_dot: a force jump at first touch, 1e3 N here instead of 3e-2 N), a wrong
  // sign of d_dot, and a clamp that lets the surface pull. Nonzero damping: every shipped configuration has 0.
  for (double exponent : {1.5, 1.0}) {
    SurfaceConfig config;
    config.stiffness = 1e4;
    config.exponent = exponent;
    config.damping = 1e4;
    const ContactSurface surface(config);
    const double height = -0.03;
    for (double d : {1e-4, 1e-3, 5e-3})
      for (double z_dot : {-1.0, -0.1, 0.0, 0.1, 0.5}) {
        const double d_dot = -z_dot;  // moving down (z_dot < 0) presses in
        const double d_e = std::pow(d, exponent);
        const double expected = std::max(0.0, config.stiffness * d_e + config.damping * d_e * d_dot);
        const Vec3 f = surface.force(Vec3(height - d, 1.0, 1.0), Vec3(z_dot, 0.3, -0.2), height);
        EXPECT_NEAR(f[0], expected, 1e-9 * (1.0 + expected))
            << "e = " << exponent << ", d = " << d << ", z_dot = " << z_dot;
        EXPECT_EQ(f[1], 0.0);
        EXPECT_EQ(f[2], 0.0);
      }
    // Pressing in at 0.1 m/s, 1 mm deep: the damping force is lambda d^e 0.1, a tenth of the elastic one.
    const double d = 1e-3, d_e = std::pow(d, exponent);
    const double damping_force = surface.force(Vec3(height - d, 0, 0), Vec3(-0.1, 0, 0), height)[0] -
                                 surface.force(Vec3(height - d, 0, 0), Vec3::Zero(), height)[0];
    EXPECT_NEAR(damping_force, config.damping * d_e * 0.1, 1e-9) << "e = " << exponent;
    // Leaving the surface fast enough, k + lambda d_dot < 0: the clamp gives exactly 0, never a pull.
    EXPECT_EQ(surface.force(Vec3(height - d, 0, 0), Vec3(2.0, 0, 0), height)[0], 0.0) << "e = " << exponent;
  }
}

// RK4 at 20 substeps of a 20.5 ms period conserves energy to about 1e-9 relatively over 2 s on this motion;
// 1e-6 leaves room while still catching a wrong sign or a missing term (those drift by percent).
constexpr double kEnergyDrift = 1e-6;

TEST(Plant, EnergyIsConservedWithoutInputFrictionOrDamping) {
  const double dt = 5.0 / 244.0;
  SurfaceConfig surface;
  surface.enabled = false;
  Plant plant(conservative_plant(), surface, dt);
  const Vec6 x0 = stack(Vec3(0.0, 2.0, 1.0), Vec3(0.0, 1.5, -2.0));
  plant.reset(x0, -1.0);
  const double e0 = plant.energy(x0, -1.0);
  for (int j = 0; j < 100; ++j) plant.step(Vec3::Zero(), Vec3::Zero());
  EXPECT_NEAR(plant.energy(plant.state(), -1.0), e0, kEnergyDrift * std::abs(e0));
  EXPECT_GT((velocity(plant.state()) - velocity(x0)).norm(), 0.1) << "the motion must exchange energy";
}

TEST(Plant, EnergyIsConservedThroughContact) {
  const double dt = 5.0 / 244.0;
  SurfaceConfig surface;  // Hertz, no damping
  PlantConfig config = conservative_plant();
  config.counterbalance_N = 0.0;
  Plant plant(config, surface, dt);
  const double height = -0.03;
  // Falls under gravity from 1 cm above the surface, with the arm swinging: bounces on the surface.
  const Vec6 x0 = stack(Vec3(height + 0.01, 2.0, 1.0), Vec3(0.0, 0.5, -0.5));
  plant.reset(x0, height);
  const double e0 = plant.energy(x0, height);
  double f_max = 0.0, worst = 0.0;
  for (int j = 0; j < 100; ++j) {
    plant.step(Vec3::Zero(), Vec3::Zero());
    f_max = std::max(f_max, plant.contact_force()[0]);
    worst = std::max(worst, std::abs(plant.energy(plant.state(), height) - e0));
  }
  EXPECT_GT(f_max, 10.0) << "the test must go through contact";
  EXPECT_LT(worst, kEnergyDrift * std::abs(e0) + 1e-9);
}

TEST(Plant, FrictionDissipatesEnergy) {
  const double dt = 5.0 / 244.0;
  PlantConfig config = conservative_plant();
  config.viscous_friction = Vec3(20, 2, 1);
  SurfaceConfig surface;
  surface.enabled = false;
  Plant plant(config, surface, dt);
  const Vec6 x0 = stack(Vec3(0.0, 2.0, 1.0), Vec3(0.1, 1.0, -1.0));
  plant.reset(x0, -1.0);
  double previous = plant.energy(x0, -1.0);
  for (int j = 0; j < 50; ++j) {
    plant.step(Vec3::Zero(), Vec3::Zero());
    const double e = plant.energy(plant.state(), -1.0);
    EXPECT_LT(e, previous + kRoundOff);
    previous = e;
  }
}

TEST(Plant, RestingOnTheSurfaceTheForceCarriesTheLoad) {
  // The arm pushes down with a constant effort; friction lets it settle. At rest the contact force equals
  // the net load (weight - counterbalance - drive effort) and follows the stiffness law at that depth.
  const double dt = 5.0 / 244.0;
  PlantConfig config;
  config.viscous_friction = Vec3(200, 2, 1);
  SurfaceConfig surface;
  Plant plant(config, surface, dt);
  const double height = -0.03;
  plant.reset(stack(Vec3(height + 0.002, 2.0, 1.5), Vec3::Zero()), height);
  const Vec3 command(-5.0, 0.0, 0.0);  // 5 N down
  for (int j = 0; j < 1000; ++j) plant.step(command, Vec3::Zero());
  const double load =
      config.link_mass_kg.sum() * config.gravity_mps2 - config.counterbalance_N - config.drive_gain[0] * command[0];
  const double f1 = plant.contact_force()[0];
  constexpr double kSettled = 1e-6;  // [N]: residual of the decayed transient after 20 s
  EXPECT_NEAR(f1, load, kSettled);
  const double depth = height - plant.state()[0];
  EXPECT_NEAR(f1, surface.stiffness * std::pow(depth, surface.exponent), kRoundOff * f1);
}

TEST(Plant, CommandIsHeldOverThePeriod) {
  // With a constant effort from rest on a free prismatic axis, z1 follows a t^2 / 2 exactly (RK4 is exact
  // for polynomials of degree <= 4), so one period with substeps equals the closed form.
  const double dt = 5.0 / 244.0;
  PlantConfig config = conservative_plant();
  config.gravity_mps2 = 0.0;
  config.counterbalance_N = 0.0;
  SurfaceConfig surface;
  surface.enabled = false;
  Plant plant(config, surface, dt);
  plant.reset(stack(Vec3(0, 2, 1), Vec3::Zero()), -1.0);
  plant.step(Vec3(3.0, 0, 0), Vec3::Zero());
  const double a = 3.0 / ScaraModel(config).mass_matrix(Vec3(0, 2, 1))(0, 0);
  EXPECT_NEAR(plant.state()[0], 0.5 * a * dt * dt, kRoundOff);
  EXPECT_NEAR(plant.state()[3], a * dt, kRoundOff);
}

}  // namespace
}  // namespace mrlc
