// Eq. 28's constant gains and the pbar check of MODEL.md erratum 6.
#include "legsync/control/gain_design.hpp"

#include <gtest/gtest.h>

#include "../common/legs.hpp"

namespace legsync {
namespace {

TEST(GainDesign, Eq28FromABound) {
  RegressorBound bound;
  Regressor r;
  r.Y << 1.0, -2.0, 3.0, 0.5, 0.0, 1.5, -0.5, 2.0;
  r.w << -4.0, 0.0;
  bound.include(r);
  r.Y << -3.0, 1.0, 1.0, 0.0, 0.0, -1.0, 2.5, -1.0;
  r.w << 1.0, 0.0;
  bound.include(r);
  const Vector4 pbar(1.0, 2.0, 3.0, 4.0);
  const Vector2 k = eq28_gains(bound, pbar, 0.1);
  // Ybar = [[3, 2, 3, 0.5], [0, 1.5, 2.5, 2]], wbar = [4, 0]
  EXPECT_NEAR(k[0], 3 * 1 + 2 * 2 + 3 * 3 + 0.5 * 4 + 4 + 0.1, 1e-12);
  EXPECT_NEAR(k[1], 0 + 1.5 * 2 + 2.5 * 3 + 2 * 4 + 0 + 0.1, 1e-12);
}

TEST(GainDesign, PrintedSlaveBoundsDoNotBoundTheSlave) {
  // MODEL.md erratum 6: the printed pbar_s = [6.2, 3.06, 2.6, 0] against p_s = [14.05, 6.71, 6.28, 0].
  const LegModel slave = LegModel::from_physical(test::paper_slave());
  const auto unbounded = unbounded_parameters(slave, Vector4(6.2, 3.06, 2.6, 0.0));
  ASSERT_EQ(unbounded.size(), 3u);
  EXPECT_EQ(unbounded[0].name, "alpha");
  EXPECT_EQ(unbounded[1].name, "beta");
  EXPECT_EQ(unbounded[2].name, "epsilon");
  EXPECT_TRUE(unbounded_parameters(slave, default_pbar(slave)).empty());
  EXPECT_NEAR(default_pbar(slave)[0], 14.5471, 1e-4);  // SCENARIO.md's comment
}

TEST(GainDesign, BoundAlongAPathAtRestIsGravity) {
  // At rest (dq = ddq = 0) the regressor is pure gravity: Ybar = rho2 |c1|, ... and the
  // gains are the static torque bound plus xi.
  const LegModel leg = LegModel::from_physical(test::paper_master());
  JointReference rest;
  rest.q = {-1.2, 0.8};
  const RegressorBound bound = regressor_bound_along(leg, {rest});
  const Vector2 k = eq28_gains(bound, leg.p().cwiseAbs(), 0.0);
  const Vector2 g = gravity(leg, JointTrig(rest.q));
  // With pbar = |p| and signs all aligned the bound is tight for joint 2 (g2 = rho2 eps c12).
  EXPECT_NEAR(k[1], std::abs(g[1]), 1e-12);
  EXPECT_GE(k[0], std::abs(g[0]) - 1e-12);
}

}  // namespace
}  // namespace legsync
