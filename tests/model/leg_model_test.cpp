// LegModel: the base parameters of MODEL.md, and the refusal of legs that are not legs.
#include "legsync/model/leg_model.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "../common/legs.hpp"

namespace legsync {
namespace {

TEST(LegModel, BaseParametersFollowModelMd) {
  const PhysicalLegParameters p = test::paper_master(0.3);
  const BaseLegParameters b = LegModel::from_physical(p).base();
  EXPECT_DOUBLE_EQ(b.alpha, p.I1 + p.m1 * p.lc1 * p.lc1 + p.Ie + p.me * p.lce * p.lce + p.me * p.l1 * p.l1);
  EXPECT_DOUBLE_EQ(b.beta, p.Ie + p.me * p.lce * p.lce);
  EXPECT_DOUBLE_EQ(b.epsilon, p.me * p.l1 * p.lce * std::cos(0.3));
  EXPECT_DOUBLE_EQ(b.eta, p.me * p.l1 * p.lce * std::sin(0.3));
  EXPECT_DOUBLE_EQ(b.rho1, p.m1 * p.lc1 * p.l1 - p.I1 - p.m1 * p.lc1 * p.lc1);
  EXPECT_DOUBLE_EQ(b.rho2, 9.81 / p.l1);
  // MODEL.md: (alpha - beta + rho1) = (m1 lc1 + me l1) l1.
  EXPECT_NEAR(b.alpha - b.beta + b.rho1, (p.m1 * p.lc1 + p.me * p.l1) * p.l1, 1e-12);
}

TEST(LegModel, BaseFormKeepsItsParameters) {
  const BaseLegParameters b = LegModel::from_physical(test::paper_slave()).base();
  const LegModel again = LegModel::from_base(b);
  EXPECT_EQ(again.p(), b.p());
  EXPECT_FALSE(again.physical().has_value());
}

std::string refusal(const PhysicalLegParameters& p) {
  try {
    (void)LegModel::from_physical(p);
  } catch (const LegParameterError& error) {
    return error.parameter();
  }
  return "accepted";
}

TEST(LegModel, RefusesNonPhysicalLegsNamingTheParameter) {
  PhysicalLegParameters p = test::paper_master();
  p.me = -1.0;
  EXPECT_EQ(refusal(p), "me");
  p = test::paper_master();
  p.l1 = 0.0;
  EXPECT_EQ(refusal(p), "l1");
  p = test::paper_master();
  p.l2 = -0.5;
  EXPECT_EQ(refusal(p), "l2");
  p = test::paper_master();
  p.Ie = -0.1;
  EXPECT_EQ(refusal(p), "Ie");
  p = test::paper_master();
  p.delta_e = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(refusal(p), "delta_e");
  p = test::paper_master();
  p.I1 = std::numeric_limits<double>::infinity();
  EXPECT_EQ(refusal(p), "I1");
}

TEST(LegModel, RefusesABaseFormWhoseInertiaIsNotPositiveDefinite) {
  BaseLegParameters b = LegModel::from_physical(test::paper_master()).base();
  b.epsilon = 10.0;  // alpha beta - beta^2 - epsilon^2 < 0: H(q2 = 0) is indefinite
  EXPECT_THROW((void)LegModel::from_base(b), LegParameterError);
  b = LegModel::from_physical(test::paper_master()).base();
  b.beta = 0.0;
  EXPECT_THROW((void)LegModel::from_base(b), LegParameterError);
}

}  // namespace
}  // namespace legsync
