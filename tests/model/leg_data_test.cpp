// The workspace holds exactly what the free functions compute.
#include "legsync/model/leg_data.hpp"

#include <gtest/gtest.h>

#include "../common/legs.hpp"

namespace legsync {
namespace {

TEST(LegData, WorkspaceMatchesTheFreeFunctions) {
  std::mt19937 rng(17);
  LegData data;
  for (int k = 0; k < 100; ++k) {
    const LegModel leg = LegModel::from_physical(test::random_leg(rng));
    const Vector2 q = test::random_vector(rng, 3.0), dq = test::random_vector(rng, 3.0);
    const Vector2 dq_r = test::random_vector(rng, 3.0), ddq_r = test::random_vector(rng, 10.0);
    const Vector2 tau = test::random_vector(rng, 50.0);
    update_dynamics(leg, q, dq, data);
    update_regressor(leg, dq_r, ddq_r, data);
    update_kinematics(leg, data);
    const JointTrig trig(q);
    EXPECT_EQ(data.H, inertia(leg, trig));
    EXPECT_EQ(data.C, coriolis(leg, trig, dq));
    EXPECT_EQ(data.g, gravity(leg, trig));
    EXPECT_EQ(data.regressor.Y, regressor(leg, trig, dq, dq_r, ddq_r).Y);
    EXPECT_EQ(data.foot, forward_kinematics(leg, q));
    EXPECT_EQ(data.J, jacobian(leg, trig));
    EXPECT_NEAR((acceleration(data, tau) - forward_dynamics(leg, q, dq, tau)).norm(), 0.0, 1e-12);
  }
}

}  // namespace
}  // namespace legsync
