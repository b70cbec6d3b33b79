// The circle in joint space: forward kinematics returns the path, the derivatives are the
// derivatives, q1 is continuous across +-pi, and unfollowable paths are refused with their
// time and point.
#include "legsync/trajectory/circle.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <string>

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
  const CircleTrajectory trajectory(paper_path(), LegModel::from_physical(test::paper_master()), 15.0);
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
    const CircleTrajectory trajectory(path, leg, 15.0);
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
  const CircleTrajectory trajectory(path, LegModel::from_physical(test::paper_master()), 20.0);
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
  // [0, 2] m): q1 turns once per revolution, winding number 1. The path is tabled over one
  // revolution, and evaluate shifts q1 by 2 pi per revolution, over a 10^7 s run (3.2 million
  // revolutions).
  CirclePath path;
  path.center = {0.0, 0.0};
  path.radius = 1.3;
  path.omega = 2.0;
  path.phase = 0.0;
  const double period = std::numbers::pi;
  const CircleTrajectory trajectory(path, LegModel::from_physical(test::paper_master()), 1e7);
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
  const CircleTrajectory trajectory(path, leg, 1e9);
  const DesiredState a = trajectory.evaluate(0.0), b = trajectory.evaluate(7.3e8);
  EXPECT_EQ(a.joints.q, b.joints.q);
  EXPECT_NEAR(a.foot[0], 0.9, 1e-15);
  EXPECT_EQ(b.joints.dq, Vector2::Zero());
  EXPECT_NEAR((forward_kinematics(leg, b.joints.q) - b.foot).norm(), 0.0, 1e-12);
  path.center = {2.5, 0.0};  // the still point out of reach
  EXPECT_THROW((void)CircleTrajectory(path, leg, 1e9), PathError);
}

TEST(Circle, UnreachablePathIsRefusedWithItsTimeAndPoint) {
  CirclePath path = paper_path();
  path.center = {0.5, -1.5};  // reaches (0.5, -1.9) at omega t + phase = pi/2, distance 1.96 < 2
  path.radius = 0.7;          // now (0.5, -2.2): out of reach
  try {
    const CircleTrajectory trajectory(path, LegModel::from_physical(test::paper_master()), 15.0);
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
    const CircleTrajectory trajectory(path, LegModel::from_physical(test::paper_master()), 15.0);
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
      const CircleTrajectory trajectory(path, leg, 25.0);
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
  const CircleTrajectory trajectory(paper_path(), leg, 3.0);  // period 10 s
  ASSERT_TRUE(trajectory.has_table());
  EXPECT_LE(trajectory.table_intervals(), 1024u);
  for (double t : {0.0, 1.234, 2.999, 3.0}) {
    EXPECT_NEAR((trajectory.evaluate(t).joints.q - trajectory.exact_evaluate(t).joints.q).norm(), 0.0, 1e-12);
  }
  // Past the duration (outside the table) the inverse kinematics itself.
  EXPECT_EQ(trajectory.evaluate(3.5).joints.q, trajectory.exact_evaluate(3.5).joints.q);
}

/// A random circle and leg: the hip inside or outside the circle, some paths out of reach or
/// through a singularity, either direction and knee, runs shorter and longer than a revolution.
struct RandomCircle {
  CirclePath path;
  LegModel leg = LegModel::from_physical(test::paper_master());
  double duration = 0.0;
  double singularity_threshold = kDefaultSingularityThreshold;  ///< or a wide 0.5, |sin q2|
};

RandomCircle random_circle(std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  RandomCircle c;
  PhysicalLegParameters leg = test::random_leg(rng);
  c.leg = LegModel::from_physical(leg);
  const double reach = leg.l1 + leg.l2;
  c.path.radius = (0.05 + 0.5 * unit(rng)) * reach;
  c.path.center = test::random_vector(rng, 0.7 * reach);
  c.path.omega = (unit(rng) < 0.5 ? -1.0 : 1.0) * (0.2 + 5.0 * unit(rng));
  c.path.phase = 2.0 * std::numbers::pi * unit(rng) - std::numbers::pi;
  c.path.knee = unit(rng) < 0.5 ? 1 : -1;
  c.duration = (0.2 + 2.0 * unit(rng)) * c.path.period();
  // A wide threshold in a third of the paths: a path that stays within reach passes the default
  // one's band (|D| > 0.9999995) too rarely.
  if (unit(rng) < 1.0 / 3.0) c.singularity_threshold = 0.5;
  return c;
}

/// The first of n + 1 evenly spaced times in [from, to] at which the inverse kinematics refuses
/// the path's point (only_unreachable: as out of reach), if there is one.
std::optional<double> first_sampled_refusal(const RandomCircle& c, double from, double to, int n,
                                            bool only_unreachable) {
  for (int k = 0; k <= n; ++k) {
    const double t = from + (to - from) * k / n;
    Vector2 x, dx, ddx;
    c.path.foot(t, x, dx, ddx);
    const InverseKinematicsStatus status =
        inverse_kinematics(c.leg, x, c.path.knee, c.singularity_threshold).status;
    if (status == InverseKinematicsStatus::unreachable ||
        (!only_unreachable && status == InverseKinematicsStatus::singular)) {
      return t;
    }
  }
  return std::nullopt;
}

TEST(Circle, PathCheckAgreesWithTheInverseKinematicsAtEveryPointOfRandomPaths) {
  // The closed-form check against the inverse kinematics itself at 20001 points of the checked
  // span (one revolution at most). An accepted path has no refused point. A path with a point
  // out of reach is refused for that, at the first such point (to a sampling step), or at an
  // excursion between two points, found by sampling the step after the time named; a path
  // within reach that passes a singularity is refused for it in the same way.
  std::mt19937 rng(20261214);
  int accepted = 0, unreachable = 0, singular = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const RandomCircle c = random_circle(rng);
    SCOPED_TRACE(::testing::Message()
                 << "trial " << trial << ": center (" << c.path.center.transpose() << "), radius "
                 << c.path.radius << ", omega " << c.path.omega << ", threshold " << c.singularity_threshold);
    const double span = std::min(c.duration, c.path.period());
    const int n = 20000;
    const double step = span / n;
    std::optional<PathError> refusal;
    try {
      CircleTrajectory::check_path(c.path, c.leg, c.duration, c.singularity_threshold);
    } catch (const PathError& error) {
      refusal = error;
    }
    if (!refusal) {
      const auto sampled = first_sampled_refusal(c, 0.0, span, n, false);
      EXPECT_FALSE(sampled) << "accepted, but the point at t = " << *sampled << " is refused";
      ++accepted;
      continue;
    }
    const double t = refusal->time();
    ASSERT_GE(t, 0.0);
    ASSERT_LE(t, span * (1.0 + 1e-12));
    Vector2 x, dx, ddx;
    c.path.foot(t, x, dx, ddx);
    EXPECT_NEAR((refusal->point() - x).norm(), 0.0, 1e-12);
    const std::string message = refusal->what();
    const bool out_of_reach = message.find("out of the master leg's reach") != std::string::npos;
    EXPECT_NE(out_of_reach, message.find("singularity") != std::string::npos) << message;
    (out_of_reach ? unreachable : singular) += 1;
    const auto sampled = first_sampled_refusal(c, 0.0, span, n, out_of_reach);
    if (!out_of_reach) {
      EXPECT_FALSE(first_sampled_refusal(c, 0.0, span, n, true)) << message;
    }
    // None before the time named, one right after it.
    if (sampled) {
      EXPECT_GE(*sampled, t - step) << message;
    }
    const bool refused_after = (sampled && *sampled <= t + step) ||
                               first_sampled_refusal(c, t, std::min(t + step, span), 20000, out_of_reach);
    EXPECT_TRUE(refused_after) << message;
  }
  // The random paths cover every outcome.
  EXPECT_GT(accepted, 50);
  EXPECT_GT(unreachable, 50);
  EXPECT_GT(singular, 5);
}

TEST(Circle, ThighAngleOfRandomPathsIsTheUnwrappedInverseKinematics) {
  // q1 against an independent unwrapping: the principal value of the inverse kinematics at
  // steps of 1/4000 of a revolution, each moved by whole turns next to the one before, from
  // the principal value at t = 0. Paths round the hip and beside it, over 2.5 revolutions.
  std::mt19937 rng(7);
  int round_the_hip = 0, beside = 0;
  for (int trial = 0; trial < 3000 && (round_the_hip < 20 || beside < 20); ++trial) {
    RandomCircle c = random_circle(rng);
    c.duration = 2.5 * c.path.period();
    std::optional<CircleTrajectory> trajectory;
    try {
      trajectory.emplace(c.path, c.leg, c.duration, c.singularity_threshold);
    } catch (const PathError&) {
      continue;
    }
    SCOPED_TRACE(::testing::Message() << "trial " << trial << ": center (" << c.path.center.transpose()
                                      << "), radius " << c.path.radius << ", omega " << c.path.omega);
    (c.path.center.norm() < c.path.radius ? round_the_hip : beside) += 1;
    const double step = c.path.period() / 4000.0;
    double unwrapped = 0.0;
    double largest_difference = 0.0;
    for (int k = 0; k <= 10000; ++k) {
      const double t = k * step;
      Vector2 x, dx, ddx;
      c.path.foot(t, x, dx, ddx);
      const double principal = inverse_kinematics(c.leg, x, c.path.knee, 0.0).q[0];
      const double turn = 2.0 * std::numbers::pi;
      unwrapped = k == 0 ? principal : principal + turn * std::round((unwrapped - principal) / turn);
      for (const DesiredState& d : {trajectory->evaluate(t), trajectory->exact_evaluate(t)}) {
        largest_difference = std::max(largest_difference, std::abs(d.joints.q[0] - unwrapped));
      }
    }
    EXPECT_LT(largest_difference, 1e-9);
  }
  EXPECT_GE(round_the_hip, 20);
  EXPECT_GE(beside, 20);
}

}  // namespace
}  // namespace legsync
