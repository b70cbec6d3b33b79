// The sliding-mode law (MODEL.md): its pieces, and the Lyapunov guarantee of eq. 28 with
// the regressor gain, checked through the real dynamics.
#include "legsync/control/sliding_mode.hpp"

#include <gtest/gtest.h>

#include "../common/legs.hpp"
#include "legsync/control/gain_design.hpp"

namespace legsync {
namespace {

TEST(SlidingMode, SwitchingFunctions) {
  EXPECT_EQ(switching_function(Switching::sign, 0.3, 0.05), 1.0);
  EXPECT_EQ(switching_function(Switching::sign, -1e-12, 0.05), -1.0);
  EXPECT_EQ(switching_function(Switching::sign, 0.0, 0.05), 0.0);
  EXPECT_DOUBLE_EQ(switching_function(Switching::saturation, 0.02, 0.05), 0.4);
  EXPECT_EQ(switching_function(Switching::saturation, 0.2, 0.05), 1.0);
  EXPECT_EQ(switching_function(Switching::saturation, -0.2, 0.05), -1.0);
  EXPECT_DOUBLE_EQ(switching_function(Switching::tanh, 0.02, 0.05), std::tanh(0.4));
}

TEST(SlidingMode, ConstantGainLaw) {
  const LegModel leg = LegModel::from_physical(test::paper_master());
  SlidingModeParameters params;
  params.lambda = {5.0, 3.0};
  params.switching = Switching::saturation;
  params.boundary_layer = 0.05;
  params.gain = GainType::constant;
  params.k = {100.0, 40.0};
  JointReference ref;
  ref.q = {-1.5, 1.5};
  ref.dq = {0.1, -0.2};
  const Vector2 q(-1.51, 1.499), dq(0.12, -0.19);
  const SlidingModeOutput out = sliding_mode_control(params, leg, q, dq, ref);
  const Vector2 e = ref.q - q;
  const Vector2 sigma = (ref.dq - dq) + Vector2(5.0 * e[0], 3.0 * e[1]);
  EXPECT_NEAR((out.error - e).norm(), 0.0, 1e-15);
  EXPECT_NEAR((out.sigma - sigma).norm(), 0.0, 1e-15);
  EXPECT_NEAR(out.tau[0], 100.0 * std::clamp(sigma[0] / 0.05, -1.0, 1.0), 1e-12);
  EXPECT_NEAR(out.tau[1], 40.0 * std::clamp(sigma[1] / 0.05, -1.0, 1.0), 1e-12);
}

TEST(SlidingMode, RegressorGainGuaranteesTheReachingCondition) {
  // With k_n = sum_j |Y_nj| pbar_j + |w_n| + xi and |p| <= pbar, V = 1/2 sigma^T H sigma has
  // dV/dt = sigma^T (Y p + w - tau) <= -xi sum |sigma_n| under sign switching (MODEL.md).
  // dV/dt is computed here from the leg's forward dynamics, not from that formula.
  std::mt19937 rng(3);
  for (int legs = 0; legs < 10; ++legs) {
    const LegModel leg = LegModel::from_physical(test::random_leg(rng));
    SlidingModeParameters params;
    params.lambda = {4.0, 6.0};
    params.switching = Switching::sign;
    params.gain = GainType::regressor;
    params.pbar = leg.p().cwiseAbs().array() + 0.2;
    params.xi = 0.5;
    for (int k = 0; k < 100; ++k) {
      const Vector2 q = test::random_vector(rng, 3.0), dq = test::random_vector(rng, 3.0);
      JointReference ref;
      ref.q = q + test::random_vector(rng, 0.3);
      ref.dq = test::random_vector(rng, 3.0);
      ref.ddq = test::random_vector(rng, 10.0);
      const SlidingModeOutput out = sliding_mode_control(params, leg, q, dq, ref);
      const Vector2 ddq = forward_dynamics(leg, q, dq, out.tau);
      const Vector2 ddq_r = ref.ddq + params.lambda.cwiseProduct(ref.dq - dq);
      const Vector2 dsigma = ddq_r - ddq;  // sigma = dq_r - dq
      const double h = 1e-7;
      const Matrix2 dH =
          (inertia(leg, JointTrig(q + h * dq)) - inertia(leg, JointTrig(q - h * dq))) / (2 * h);
      const double dV =
          out.sigma.dot(inertia(leg, JointTrig(q)) * dsigma) + 0.5 * out.sigma.dot(dH * out.sigma);
      EXPECT_LE(dV, -params.xi * out.sigma.cwiseAbs().sum() + 1e-6 * (1.0 + out.tau.norm()));
    }
  }
}

TEST(SlidingMode, RegressorGainFormula) {
  const LegModel leg = LegModel::from_physical(test::paper_master(0.2));
  const Vector2 q(-1.0, 1.2), dq(0.3, -0.4), dq_r(0.5, 0.1), ddq_r(1.0, -2.0);
  const Regressor r = regressor(leg, JointTrig(q), dq, dq_r, ddq_r);
  const Vector4 pbar(7.0, 4.0, 3.5, 1.0);
  const Vector2 k = regressor_gain(r, pbar, 0.1);
  for (int n = 0; n < 2; ++n) {
    double expected = std::abs(r.w[n]) + 0.1;
    for (int j = 0; j < 4; ++j) expected += std::abs(r.Y(n, j)) * pbar[j];
    EXPECT_NEAR(k[n], expected, 1e-12);
  }
}

}  // namespace
}  // namespace legsync
