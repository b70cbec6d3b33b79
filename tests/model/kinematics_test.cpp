// Kinematics: IK after FK on both knee branches, refusals, the Jacobian and its derivative
// against finite differences of forward kinematics.
#include "legsync/model/kinematics.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <numbers>

#include "../common/legs.hpp"

namespace legsync {
namespace {

TEST(Kinematics, InverseAfterForwardOnBothKneeBranches) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi), knee(0.05, 3.0);
  for (int leg = 0; leg < 10; ++leg) {
    const LegModel model = LegModel::from_physical(test::random_leg(rng));
    for (int k = 0; k < 100; ++k) {
      for (int branch : {1, -1}) {
        const Vector2 q(angle(rng), branch * knee(rng));
        const Vector2 foot = forward_kinematics(model, q);
        const InverseKinematicsResult ik = inverse_kinematics(model, foot, branch);
        ASSERT_EQ(ik.status, InverseKinematicsStatus::ok);
        EXPECT_NEAR(ik.q[1], q[1], 1e-9);
        EXPECT_NEAR(std::remainder(ik.q[0] - q[0], 2.0 * std::numbers::pi), 0.0, 1e-9);
        EXPECT_NEAR((forward_kinematics(model, ik.q) - foot).norm(), 0.0, 1e-12);
      }
    }
  }
}

TEST(Kinematics, PaperStartPointGivesThePapersJoints) {
  // SCENARIO.md: the path starts at (0.9, -1.0) and q_d(0) = [-1.671, 1.666].
  const LegModel master = LegModel::from_physical(test::paper_master());
  const InverseKinematicsResult ik = inverse_kinematics(master, Vector2(0.9, -1.0), 1);
  ASSERT_EQ(ik.status, InverseKinematicsStatus::ok);
  EXPECT_NEAR(ik.q[0], -1.671, 5e-4);
  EXPECT_NEAR(ik.q[1], 1.666, 5e-4);
}

TEST(Kinematics, UnreachableAndSingularPointsAreRefused) {
  const LegModel master = LegModel::from_physical(test::paper_master());  // l1 = l2 = 1
  EXPECT_EQ(inverse_kinematics(master, Vector2(0.0, -2.5), 1).status, InverseKinematicsStatus::unreachable);
  EXPECT_EQ(inverse_kinematics(master, Vector2(2.0, 0.0), 1).status, InverseKinematicsStatus::singular);
  EXPECT_EQ(inverse_kinematics(master, Vector2(0.0, -1.99999999), 1).status,
            InverseKinematicsStatus::singular);
  // Folded knee: the foot at the hip when l1 = l2.
  EXPECT_EQ(inverse_kinematics(master, Vector2(0.0, 0.0), -1).status, InverseKinematicsStatus::singular);
  EXPECT_EQ(inverse_kinematics(master, Vector2(0.0, -1.9), 1).status, InverseKinematicsStatus::ok);
}

TEST(Kinematics, JacobianAndItsDerivativeMatchFiniteDifferences) {
  std::mt19937 rng(11);
  for (int leg = 0; leg < 10; ++leg) {
    const LegModel model = LegModel::from_physical(test::random_leg(rng));
    for (int k = 0; k < 50; ++k) {
      const Vector2 q = test::random_vector(rng, 3.0), dq = test::random_vector(rng, 4.0);
      const double h = 1e-6;
      Matrix2 numeric;
      for (int i = 0; i < 2; ++i) {
        const Vector2 step = Vector2::Unit(i) * h;
        numeric.col(i) =
            (forward_kinematics(model, q + step) - forward_kinematics(model, q - step)) / (2.0 * h);
      }
      EXPECT_NEAR((numeric - jacobian(model, JointTrig(q))).norm(), 0.0, 1e-8);
      const Matrix2 dJ_numeric =
          (jacobian(model, JointTrig(q + h * dq)) - jacobian(model, JointTrig(q - h * dq))) / (2.0 * h);
      EXPECT_NEAR((dJ_numeric - jacobian_derivative(model, JointTrig(q), dq)).norm(), 0.0, 1e-7);
      EXPECT_NEAR(jacobian(model, JointTrig(q)).determinant(), model.l1() * model.l2() * std::sin(q[1]),
                  1e-12);
    }
  }
}

}  // namespace
}  // namespace legsync
