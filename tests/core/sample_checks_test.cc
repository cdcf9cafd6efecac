// The input checks every role applies to what arrives from another process (mrlc/sample_checks.h): the
// workspace bound at both of its edges, per joint, and every field of every kind of sample checked on its
// own (a forger may spoil one field and leave the others clean).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "mrlc/sample_checks.h"

namespace mrlc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

PlantConfig plant() {
  PlantConfig p;
  p.joint_lower = Vec3(-0.2, 0.0, 0.3);
  p.joint_upper = Vec3(0.1, 2.9, 2.6);
  return p;
}

/// A state inside the workspace: the middle of the joint range, some velocity.
Vec6 inside() {
  Vec6 x;
  x << -0.05, 1.45, 1.45, 0.3, -1.0, 2.0;
  return x;
}

TEST(SampleChecks, TheWorkspaceIsTheJointLimitsWidenedByTheirSpanOnEachSide) {
  const SampleChecks checks(plant());
  const Vec3 lower = plant().joint_lower, upper = plant().joint_upper, span = upper - lower;
  EXPECT_EQ(checks.position_min(), Vec3(lower - span));
  EXPECT_EQ(checks.position_max(), Vec3(upper + span));
  EXPECT_NEAR(checks.position_min()[0], -0.5, 1e-15);
  EXPECT_NEAR(checks.position_max()[2], 4.9, 1e-15);
}

TEST(SampleChecks, AMeasuredPositionOnTheBoundIsAcceptedJustBeyondItRefusedAtEitherEdgeOfEveryJoint) {
  const SampleChecks checks(plant());
  for (int i = 0; i < kJoints; ++i) {
    SCOPED_TRACE("joint " + std::to_string(i + 1));
    for (const bool upper : {false, true}) {
      const double bound = upper ? checks.position_max()[i] : checks.position_min()[i];
      const double beyond = std::nextafter(bound, upper ? kInf : -kInf);
      // Outside the joint limit by less than the span: still accepted (the end stops are springs).
      const double past_limit = upper ? plant().joint_upper[i] + 1e-3 : plant().joint_lower[i] - 1e-3;
      Vec6 x = inside();
      x[i] = bound;
      EXPECT_EQ(checks.measured_state(x), nullptr) << (upper ? "upper" : "lower") << " bound itself";
      x[i] = past_limit;
      EXPECT_EQ(checks.measured_state(x), nullptr) << "past the joint limit by less than the span";
      x[i] = beyond;
      const char* why = checks.measured_state(x);
      ASSERT_NE(why, nullptr) << (upper ? "upper" : "lower") << " bound + 1 ulp";
      EXPECT_STREQ(why, "a joint position outside the workspace (the joint limits widened by their span)");
    }
  }
}

TEST(SampleChecks, VelocitiesAreOnlyRequiredToBeFinite) {
  const SampleChecks checks(plant());
  Vec6 x = inside();
  x.tail<3>() = Vec3(1e6, -1e6, 1e300);
  EXPECT_EQ(checks.measured_state(x), nullptr);
}

TEST(SampleChecks, EveryRowOfAMeasuredStateIsCheckedForNonFiniteValuesOnItsOwn) {
  const SampleChecks checks(plant());
  for (int row = 0; row < kState; ++row)
    for (const double bad : {kNaN, kInf, -kInf}) {
      Vec6 x = inside();
      x[row] = bad;
      EXPECT_NE(checks.measured_state(x), nullptr) << "row " << row << " = " << bad;
    }
  EXPECT_EQ(checks.measured_state(inside()), nullptr);
}

TEST(SampleChecks, ACommandAndItsFeedforwardAreCheckedFieldByField) {
  const SampleChecks checks(plant());
  const Vec3 u(40.0, -3.0, 1.0), m(-2.0, 0.5, 0.25);
  EXPECT_EQ(checks.command(u, m), nullptr);
  EXPECT_EQ(checks.command(Vec3::Constant(1e12), Vec3::Constant(-1e12)), nullptr)
      << "beyond the effort limit is physical (the drive saturates)";
  for (int i = 0; i < kJoints; ++i)
    for (const double bad : {kNaN, kInf, -kInf}) {
      Vec3 bad_u = u, bad_m = m;
      bad_u[i] = bad;
      bad_m[i] = bad;
      EXPECT_STREQ(checks.command(bad_u, m), "a non-finite value (nan or inf)") << "u_" << i + 1 << " = " << bad;
      EXPECT_STREQ(checks.command(u, bad_m), "a non-finite value (nan or inf)") << "m_" << i + 1 << " = " << bad;
    }
}

TEST(SampleChecks, AForceIsCheckedFieldByField) {
  const SampleChecks checks(plant());
  EXPECT_EQ(checks.force(Vec3(5.0, 0.0, -1e9)), nullptr);
  for (int i = 0; i < kJoints; ++i) {
    Vec3 f(5.0, 0.0, 0.0);
    f[i] = kNaN;
    EXPECT_NE(checks.force(f), nullptr) << "f_" << i + 1;
  }
}

TEST(SampleChecks, AProfileIsRefusedForOneBadValueAnywhere) {
  const SampleChecks checks(plant());
  const FeedforwardProfile good(5, Vec3(1.0, -2.0, 3.0));
  EXPECT_EQ(checks.profile(good), nullptr);
  EXPECT_EQ(checks.profile(FeedforwardProfile{}), nullptr);
  for (std::size_t j : {std::size_t{0}, std::size_t{2}, std::size_t{4}})
    for (int i = 0; i < kJoints; ++i) {
      FeedforwardProfile bad = good;
      bad[j][i] = -kInf;
      EXPECT_NE(checks.profile(bad), nullptr) << "m(" << j << ")_" << i + 1;
    }
}

TEST(SampleChecks, EveryFigureOfASummaryIsCheckedOnItsOwn) {
  const SampleChecks checks(plant());
  TrialSummary good;
  good.trial = 3;
  good.w_inf = Vec3(1e-3, 2e-3, 3e-3);
  good.e_inf = Vec3(1e-2, 2e-2, 3e-2);
  good.w_true_inf = Vec3(4e-3, 5e-3, 6e-3);
  good.f_max = 6.2;
  good.p_bar = 0.73;
  EXPECT_EQ(checks.summary(good), nullptr);
  std::vector<double*> (*fields)(TrialSummary&) = [](TrialSummary& s) {
    std::vector<double*> all;
    for (Vec3* v : {&s.w_inf, &s.e_inf, &s.w_true_inf})
      for (int i = 0; i < kJoints; ++i) all.push_back(&(*v)[i]);
    all.push_back(&s.f_max);
    all.push_back(&s.p_bar);
    return all;
  };
  const std::size_t count = fields(good).size();
  ASSERT_EQ(count, 11u);
  for (std::size_t f = 0; f < count; ++f)
    for (const double bad : {kNaN, kInf}) {
      TrialSummary s = good;
      *fields(s)[f] = bad;
      EXPECT_STREQ(checks.summary(s), "a non-finite value (nan or inf)") << "field " << f << " = " << bad;
    }
}

}  // namespace
}  // namespace mrlc
