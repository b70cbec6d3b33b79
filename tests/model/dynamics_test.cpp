// Dynamics against closed-form identities (MODEL.md "Properties the code must satisfy")
// and MODEL.md's hand-checked torques.
#include "legsync/model/dynamics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "../common/legs.hpp"

namespace legsync {
namespace {

TEST(Dynamics, HandCheckedTorquesOfModelMd) {
  const Vector2 q(-1.2, 0.9), dq(0.7, -1.3), ddq(2.5, -1.5);
  const Vector2 with_offset = inverse_dynamics(LegModel::from_physical(test::paper_master(0.3)), q, dq, ddq);
  EXPECT_NEAR(with_offset[0], 57.3507485012575, 1e-11);
  EXPECT_NEAR(with_offset[1], 34.7096686945051, 1e-11);
  const Vector2 straight = inverse_dynamics(LegModel::from_physical(test::paper_master(0.0)), q, dq, ddq);
  EXPECT_NEAR(straight[0], 59.1228418698532, 1e-11);
  EXPECT_NEAR(straight[1], 37.329118194149, 1e-11);
}

TEST(Dynamics, BaseParametersOfThePaperLegs) {
  // MODEL.md erratum 6: the slave's printed masses give p_s = [14.05, 6.71, 6.28, 0].
  const Vector4 p_s = LegModel::from_physical(test::paper_slave()).p();
  EXPECT_NEAR(p_s[0], 14.05, 0.005);
  EXPECT_NEAR(p_s[1], 6.71, 0.005);
  EXPECT_NEAR(p_s[2], 6.28, 0.005);
  EXPECT_EQ(p_s[3], 0.0);
  // Erratum 3: (alpha - beta + rho1) rho2 = (m1 lc1 + me l1) g = 3.5 g for the master.
  const LegModel master = LegModel::from_physical(test::paper_master());
  EXPECT_NEAR(master.gravity_moment() * master.base().rho2, 3.5 * 9.81, 1e-12);
}

class RandomStates : public ::testing::Test {
 protected:
  std::mt19937 rng{20261213};
};

TEST_F(RandomStates, InertiaIsSymmetricPositiveDefinite) {
  for (int leg = 0; leg < 20; ++leg) {
    const LegModel model = LegModel::from_physical(test::random_leg(rng));
    for (int k = 0; k < 50; ++k) {
      const Matrix2 H = inertia(model, JointTrig(test::random_vector(rng, 4.0)));
      EXPECT_EQ(H(0, 1), H(1, 0));
      const Eigen::SelfAdjointEigenSolver<Matrix2> eigen(H);
      EXPECT_GT(eigen.eigenvalues().minCoeff(), 0.0);
    }
  }
}

TEST_F(RandomStates, InertiaDerivativeMinusTwoCoriolisIsSkewSymmetric) {
  for (int leg = 0; leg < 20; ++leg) {
    const LegModel model = LegModel::from_physical(test::random_leg(rng));
    for (int k = 0; k < 50; ++k) {
      const Vector2 q = test::random_vector(rng, 4.0), dq = test::random_vector(rng, 5.0);
      const Vector2 x = test::random_vector(rng, 3.0);
      // dH/dt by central differences along dq: exact for this H up to O(h^2) and rounding.
      const double h = 1e-6;
      const Matrix2 dH =
          (inertia(model, JointTrig(q + h * dq)) - inertia(model, JointTrig(q - h * dq))) / (2.0 * h);
      const Matrix2 N = dH - 2.0 * coriolis(model, JointTrig(q), dq);
      EXPECT_NEAR(x.dot(N * x), 0.0, 1e-6 * (1.0 + N.norm() * x.squaredNorm()));
      EXPECT_NEAR(N(0, 0), 0.0, 1e-6 * (1.0 + dH.norm()));
      EXPECT_NEAR(N(1, 1), 0.0, 1e-6 * (1.0 + dH.norm()));
      EXPECT_NEAR(N(0, 1) + N(1, 0), 0.0, 1e-6 * (1.0 + dH.norm()));
    }
  }
}

TEST_F(RandomStates, RegressorIdentityHoldsToRounding) {
  for (int leg = 0; leg < 20; ++leg) {
    const LegModel model = LegModel::from_physical(test::random_leg(rng));
    for (int k = 0; k < 50; ++k) {
      const Vector2 q = test::random_vector(rng, 4.0), dq = test::random_vector(rng, 5.0);
      const Vector2 dq_r = test::random_vector(rng, 5.0), ddq_r = test::random_vector(rng, 20.0);
      const JointTrig trig(q);
      const Vector2 lhs =
          inertia(model, trig) * ddq_r + coriolis(model, trig, dq) * dq_r + gravity(model, trig);
      const Regressor r = regressor(model, trig, dq, dq_r, ddq_r);
      const Vector2 rhs = r.Y * model.p() + r.w;
      EXPECT_NEAR((lhs - rhs).norm(), 0.0, 1e-12 * (1.0 + lhs.norm()));
    }
  }
}

TEST_F(RandomStates, GravityIsTheGradientOfThePotential) {
  for (int leg = 0; leg < 20; ++leg) {
    const LegModel model = LegModel::from_physical(test::random_leg(rng));
    for (int k = 0; k < 20; ++k) {
      const Vector2 q = test::random_vector(rng, 4.0);
      const double h = 1e-6;
      Vector2 gradient;
      for (int i = 0; i < 2; ++i) {
        const Vector2 step = Vector2::Unit(i) * h;
        gradient[i] = (potential_energy(model, q + step) - potential_energy(model, q - step)) / (2.0 * h);
      }
      const Vector2 g = gravity(model, JointTrig(q));
      EXPECT_NEAR((gradient - g).norm(), 0.0, 1e-6 * (1.0 + g.norm()));
    }
  }
}

TEST_F(RandomStates, ForwardDynamicsInvertsInverseDynamics) {
  for (int leg = 0; leg < 20; ++leg) {
    const LegModel model = LegModel::from_physical(test::random_leg(rng));
    for (int k = 0; k < 50; ++k) {
      const Vector2 q = test::random_vector(rng, 4.0), dq = test::random_vector(rng, 5.0);
      const Vector2 ddq = test::random_vector(rng, 20.0);
      const Vector2 tau = inverse_dynamics(model, q, dq, ddq);
      EXPECT_NEAR((forward_dynamics(model, q, dq, tau) - ddq).norm(), 0.0, 1e-10 * (1.0 + ddq.norm()));
    }
  }
}

TEST(Dynamics, PhysicalGravityMatchesTheCentresOfMass) {
  // MODEL.md: g1 = (m1 lc1 + me l1) g c1 + me lce g cos(q1+q2-delta_e), g2 = me lce g cos(...).
  const PhysicalLegParameters p = test::paper_master(0.3);
  const LegModel model = LegModel::from_physical(p);
  const Vector2 q(-1.1, 0.7);
  const double shank = p.me * p.lce * 9.81 * std::cos(q[0] + q[1] - p.delta_e);
  const Vector2 g = gravity(model, JointTrig(q));
  EXPECT_NEAR(g[0], (p.m1 * p.lc1 + p.me * p.l1) * 9.81 * std::cos(q[0]) + shank, 1e-12);
  EXPECT_NEAR(g[1], shank, 1e-12);
}

}  // namespace
}  // namespace legsync
