// The reference trajectory (53), with its typos corrected, and its analytic derivatives.
#include <gtest/gtest.h>

#include <cmath>

#include "mrlc/reference_trajectory.h"

namespace mrlc {
namespace {

constexpr double kRoundOff = 1e-12;

TEST(ReferenceTrajectory, HitsThePrintedWaypoints) {
  const TaskConfig task;
  const ReferenceTrajectory trajectory(task);
  const double fs = task.sample_rate_Hz;
  const TrajectoryPoint start = trajectory.at(0.0);
  EXPECT_NEAR(start.position[0], 0.0, kRoundOff);
  EXPECT_NEAR(start.position[1], 2.017, kRoundOff);
  EXPECT_NEAR(start.position[2], 1.885, kRoundOff);
  EXPECT_NEAR(trajectory.at(1500 / fs).position[0], -0.045, kRoundOff);  // bottom of the dip
  const TrajectoryPoint end = trajectory.at(3000 / fs);
  EXPECT_NEAR(end.position[0], 0.0, kRoundOff);
  EXPECT_NEAR(end.position[1], 2.617, kRoundOff);
  EXPECT_NEAR(end.position[2], 1.385, kRoundOff);
  const TrajectoryPoint last = trajectory.at(3600 / fs);
  EXPECT_EQ(last.velocity, Vec3::Zero());
  EXPECT_NEAR(last.position[1], 2.617, kRoundOff);
  // Control steps: N = 720 steps of Delta = 5 / f_s cover the 3600 / f_s s trial.
  EXPECT_NEAR(task.steps * task.control_period_s(), 3600 / fs, kRoundOff);
}

TEST(ReferenceTrajectory, StartsAndStopsEachSegmentAtRestWithoutJerk) {
  const TaskConfig task;
  const ReferenceTrajectory trajectory(task);
  for (double t : {0.0, 3000 / task.sample_rate_Hz}) {
    const TrajectoryPoint p = trajectory.at(t);
    EXPECT_LT(p.velocity.norm(), kRoundOff) << "t = " << t;
    EXPECT_LT(p.acceleration.norm(), kRoundOff) << "t = " << t;
  }
  // z1 turns at the bottom of its dip, at rest; joints 2 and 3 are mid-motion then.
  const TrajectoryPoint bottom = trajectory.at(1500 / task.sample_rate_Hz);
  EXPECT_LT(std::abs(bottom.velocity[0]), kRoundOff);
  EXPECT_LT(std::abs(bottom.acceleration[0]), kRoundOff);
  EXPECT_GT(std::abs(bottom.velocity[1]), 0.01);
}

TEST(ReferenceTrajectory, DerivativesMatchFiniteDifferences) {
  const ReferenceTrajectory trajectory{TaskConfig{}};
  constexpr double h = 1e-5;
  // Central differences of a smooth quintic: error ~ h^2 * (third derivative ~ 0.1) plus round-off / h.
  constexpr double kFiniteDifference = 1e-8;
  for (double t = 0.1; t < 14.7; t += 0.37) {
    const TrajectoryPoint p = trajectory.at(t);
    const Vec3 velocity = (trajectory.at(t + h).position - trajectory.at(t - h).position) / (2 * h);
    const Vec3 acceleration = (trajectory.at(t + h).velocity - trajectory.at(t - h).velocity) / (2 * h);
    EXPECT_LT((velocity - p.velocity).norm(), kFiniteDifference) << "t = " << t;
    EXPECT_LT((acceleration - p.acceleration).norm(), kFiniteDifference) << "t = " << t;
  }
}

}  // namespace
}  // namespace mrlc
