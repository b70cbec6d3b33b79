// The circle in joint space: forward kinematics returns the path, the derivatives are the
// derivatives, q1 is continuous across +-pi, and unfollowable paths are refused with their
// time and point.
#include "legsync/trajectory/circle.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "../common/legs.hpp"

namespace legsync {
namespace {

CirclePath paper_path() {
  CirclePath path;
  path.center = {0.5, -1.0};
  path.radius = 0.4;
  path.omega = std::numbers::pi / 5.0;
  path.phase = std::numbers::pi;
  path.knee = 1;
  return path;
}

TEST(Circle, PaperPathStartsAtThePapersJoints) {
  const CircleTrajectory trajectory(paper_path(), LegModel::from_physical(test::paper_master()), 15.0, 1e-3);
  const DesiredState start = trajectory.evaluate(0.0);
  EXPECT_NEAR(start.foot[0], 0.9, 1e-15);
  EXPECT_NEAR(start.foot[1], -1.0, 1e-15);
  EXPECT_NEAR(start.joints.q[0], -1.671, 5e-4);
  EXPECT_NEAR(start.joints.q[1], 1.666, 5e-4);
  EXPECT_DOUBLE_EQ(trajectory.period(), 10.0);
}

TEST(Circle, JointPathMapsBackToTheFootPathWithConsistentDerivatives) {
  const LegModel leg = LegModel::from_physical(test::paper_master());
  for (int knee : {1, -1}) {
    CirclePath path = paper_path();
    path.knee = knee;
    const CircleTrajectory trajectory(path, leg, 15.0, 1e-3);
    const double h = 1e-5;
    for (double t = 0.05; t < 15.0; t += 0.37) {
      const DesiredState s = trajectory.evaluate(t);
      EXPECT_NEAR((forward_kinematics(leg, s.joints.q) - s.foot).norm(), 0.0, 1e-12);
      EXPECT_GT(knee * s.joints.q[1], 0.0);
      const DesiredState before = trajectory.evaluate(t - h), after = trajectory.evaluate(t + h);
      const Vector2 dq_numeric = (after.joints.q - before.joints.q) / (2.0 * h);
      const Vector2 ddq_numeric = (after.joints.dq - before.joints.dq) / (2.0 * h);
      EXPECT_NEAR((dq_numeric - s.joints.dq).norm(), 0.0, 1e-7);
      EXPECT_NEAR((ddq_numeric - s.joints.ddq).norm(), 0.0, 1e-6);
    }
  }
}

TEST(Circle, ThighAngleIsUnwrappedAcrossPi) {
  // A foot circling behind and below the hip with the thigh pointing back (-x), so the
  // principal value of q1 jumps between +pi and -pi. With l1 = l2 = 1 and the foot 1.3 m
  // away, q1 = foot angle - q2 / 2 = foot angle - 0.86 rad: centre the foot at pi + 0.86.
  CirclePath path;
  path.center = {1.3 * std::cos(std::numbers::pi + 0.86), 1.3 * std::sin(std::numbers::pi + 0.86)};
  path.radius = 0.3;
  path.omega = 2.0;
  path.phase = 0.0;
  const CircleTrajectory trajectory(path, LegModel::from_physical(test::paper_master()), 20.0, 1e-3);
  double previous = trajectory.evaluate(0.0).joints.q[0];
  double low = previous, high = previous;
  for (double t = 0.001; t <= 20.0; t += 0.001) {
    const double q1 = trajectory.evaluate(t).joints.q[0];
    EXPECT_LT(std::abs(q1 - previous), 0.01) << "at t = " << t;
    previous = q1;
    low = std::min(low, q1);
    high = std::max(high, q1);
  }
  EXPECT_TRUE(high > std::numbers::pi || low < -std::numbers::pi) << low << " " << high;  // it crossed
  EXPECT_LT(high - low, std::numbers::pi);
}

TEST(Circle, PathRoundTheHipKeepsQ1ContinuousOverAVeryLongRun) {
  // A foot circling the hip itself (centre 0, radius 1.3 within the paper master's reach
  // [0, 2] m): q1 turns once per revolution, winding number 1. The path is checked over one
  // revolution, and evaluate shifts q1 by 2 pi per revolution. A 10^7 s run (3.2 million
  // revolutions) at the check spacing of a 1 ms run would need 10^10 samples; checked over
  // the whole run at most 10^7, 1 s apart, which is 1/3 of a revolution: q1 would jump.
  CirclePath path;
  path.center = {0.0, 0.0};
  path.radius = 1.3;
  path.omega = 2.0;
  path.phase = 0.0;
  const double period = std::numbers::pi;
  const CircleTrajectory trajectory(path, LegModel::from_physical(test::paper_master()), 1e7, 1e-3);
  for (double start : {0.0, 12.345, 1e5 + 0.7, 9.99e6}) {
    SCOPED_TRACE(start);
    double previous = trajectory.evaluate(start).joints.q[0];
    const double first = previous;
    for (double t = start + 0.002; t <= start + 2.5 * period; t += 0.002) {
      const double q1 = trajectory.evaluate(t).joints.q[0];
      ASSERT_LT(std::abs(q1 - previous), 0.01) << "at t = " << t;
      previous = q1;
    }
    // One revolution later, the same posture with q1 a full turn further (q1 follows the
    // foot's angle, which grows with omega > 0).
    const DesiredState a = trajectory.evaluate(start + 0.1), b = trajectory.evaluate(start + 0.1 + period);
    EXPECT_NEAR(b.joints.q[0] - a.joints.q[0], 2.0 * std::numbers::pi, 1e-6);
    EXPECT_NEAR(b.joints.q[1], a.joints.q[1], 1e-6);
    // And q1 grows by a full turn per revolution from t = 0: about omega t.
    EXPECT_NEAR(first - trajectory.evaluate(0.0).joints.q[0], path.omega * start, 1e-6 * (1.0 + start));
  }
}

TEST(Circle, StillFootIsOnePointHoweverLongTheRun) {
  // omega = 0: the desired foot stands at center - radius [cos phase, sin phase].
  CirclePath path = paper_path();
  path.omega = 0.0;
  const LegModel leg = LegModel::from_physical(test::paper_master());
  const CircleTrajectory trajectory(path, leg, 1e9, 1e-3);
  const DesiredState a = trajectory.evaluate(0.0), b = trajectory.evaluate(7.3e8);
  EXPECT_EQ(a.joints.q, b.joints.q);
  EXPECT_NEAR(a.foot[0], 0.9, 1e-15);
  EXPECT_EQ(b.joints.dq, Vector2::Zero());
  EXPECT_NEAR((forward_kinematics(leg, b.joints.q) - b.foot).norm(), 0.0, 1e-12);
  path.center = {2.5, 0.0};  // the still point out of reach
  EXPECT_THROW((void)CircleTrajectory(path, leg, 1e9, 1e-3), PathError);
}

TEST(Circle, UnreachablePathIsRefusedWithItsTimeAndPoint) {
  CirclePath path = paper_path();
  path.center = {0.5, -1.5};  // reaches (0.5, -1.9) at omega t + phase = pi/2, distance 1.96 < 2
  path.radius = 0.7;          // now (0.5, -2.2): out of reach
  try {
    const CircleTrajectory trajectory(path, LegModel::from_physical(test::paper_master()), 15.0, 1e-3);
    FAIL() << "accepted an unreachable path";
  } catch (const PathError& error) {
    EXPECT_GT((error.point() - path.center).norm(), 0.69);
    EXPECT_GT(error.point().norm(), 2.0 - 1e-9);
    EXPECT_GE(error.time(), 0.0);
    EXPECT_NE(std::string(error.what()).find("t = "), std::string::npos);
    EXPECT_NE(std::string(error.what()).find("out of the master leg's reach"), std::string::npos);
  }
}

TEST(Circle, PathThroughTheStraightKneeIsRefusedAsSingular) {
  CirclePath path = paper_path();
  path.center = {0.0, -1.6};
  path.radius = 0.4;                           // touches (0, -2.0) = l1 + l2: straight knee
  path.phase = -std::numbers::pi / 2.0 + 0.3;  // not at the start
  try {
    const CircleTrajectory trajectory(path, LegModel::from_physical(test::paper_master()), 15.0, 1e-3);
    FAIL() << "accepted a singular path";
  } catch (const PathError& error) {
    const std::string message = error.what();
    EXPECT_TRUE(message.find("singularity") != std::string::npos ||
                message.find("out of the master leg's reach") != std::string::npos)
        << message;
    EXPECT_GT(error.time(), 0.0);
    EXPECT_NEAR(error.point().norm(), 2.0, 1e-3);
  }
}

TEST(Circle, PathTableMatchesTheInverseKinematics) {
  // The table (quintic Hermite between exact nodes) against exact_evaluate between its nodes,
  // over more than one revolution, for both knee branches and a foot path that passes near
  // full extension (|sin q2| down to 0.02), where the joint path's derivatives are large.
  const LegModel leg = LegModel::from_physical(test::paper_master());
  CirclePath near_straight = paper_path();
  near_straight.center = {0.3, -0.7};
  near_straight.radius = 0.15;
  for (CirclePath path : {paper_path(), near_straight}) {
    for (int knee : {1, -1}) {
      path.knee = knee;
      const CircleTrajectory trajectory(path, leg, 25.0, 1e-3);
      ASSERT_TRUE(trajectory.has_table());
      EXPECT_GE(trajectory.table_intervals(), 1024u);
      EXPECT_LE(trajectory.table_error().q, CircleTrajectory::kTableAngleTolerance);
      double largest_dq = 0.0, largest_ddq = 0.0;
      for (double t = 0.0; t < 25.0; t += 0.01) {
        const DesiredState exact = trajectory.exact_evaluate(t);
        largest_dq = std::max(largest_dq, exact.joints.dq.cwiseAbs().maxCoeff());
        largest_ddq = std::max(largest_ddq, exact.joints.ddq.cwiseAbs().maxCoeff());
      }
      double q = 0.0, dq = 0.0, ddq = 0.0, foot = 0.0;
      for (double t = 0.00123; t < 25.0; t += 0.00731) {
        const DesiredState a = trajectory.evaluate(t), b = trajectory.exact_evaluate(t);
        q = std::max(q, (a.joints.q - b.joints.q).cwiseAbs().maxCoeff());
        dq = std::max(dq, (a.joints.dq - b.joints.dq).cwiseAbs().maxCoeff());
        ddq = std::max(ddq, (a.joints.ddq - b.joints.ddq).cwiseAbs().maxCoeff());
        foot = std::max(foot, (a.foot - b.foot).cwiseAbs().maxCoeff());
      }
      // Past the first revolution q1 is shifted by 2 pi w, which rounds at 25 s to ~1e-14.
      EXPECT_LT(q, 2e-12) << knee;
      EXPECT_LT(foot, 2e-12) << knee;
      EXPECT_LT(dq, 2.0 * CircleTrajectory::kTableVelocityTolerance * (1.0 + largest_dq)) << knee;
      EXPECT_LT(ddq, 2.0 * CircleTrajectory::kTableAccelerationTolerance * (1.0 + largest_ddq)) << knee;
    }
  }
}

TEST(Circle, RunShorterThanARevolutionIsTabledOverItsDuration) {
  const LegModel leg = LegModel::from_physical(test::paper_master());
  const CircleTrajectory trajectory(paper_path(), leg, 3.0, 1e-3);  // period 10 s
  ASSERT_TRUE(trajectory.has_table());
  EXPECT_LE(trajectory.table_intervals(), 1024u);
  for (double t : {0.0, 1.234, 2.999, 3.0}) {
    EXPECT_NEAR((trajectory.evaluate(t).joints.q - trajectory.exact_evaluate(t).joints.q).norm(), 0.0, 1e-12);
  }
  // Past the duration (outside the table) the inverse kinematics itself.
  EXPECT_EQ(trajectory.evaluate(3.5).joints.q, trajectory.exact_evaluate(3.5).joints.q);
}

}  // namespace
}  // namespace legsync
