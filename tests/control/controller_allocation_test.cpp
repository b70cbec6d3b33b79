// SlidingModeController::update never allocates: a counting global operator new (this test
// binary's own, as in tests/model/allocation_test.cpp) around ten thousand updates must see
// zero, with both gains and every switching function, non-finite inputs included.
#include <gtest/gtest.h>

#include <limits>

#include "../common/allocation_counter.hpp"
#include "../common/legs.hpp"
#include "legsync/control/controller.hpp"
#include "legsync/io/scenario_reader.hpp"

namespace legsync {
namespace {

TEST(ControllerNoAllocation, TheCounterCounts) {
  // The control for the tests below: an allocation is seen.
  EXPECT_GE(test::control_allocations(), 1);
}

TEST(ControllerNoAllocation, TenThousandUpdatesOfEachKind) {
  const Scenario scenario = paper_scenario();  // loading allocates: before counting
  const LegModel& leg = scenario.slave.leg;
  SlidingModeParameters regressor = scenario.slave.controller;
  regressor.gain = GainType::regressor;
  regressor.pbar = leg.p().cwiseAbs().array() + 0.5;
  regressor.xi = 0.1;
  std::vector<SlidingModeController> controllers;
  for (Switching switching : {Switching::sign, Switching::saturation, Switching::tanh}) {
    SlidingModeParameters constant = scenario.slave.controller;
    constant.switching = switching;
    regressor.switching = switching;
    controllers.emplace_back(leg, constant);
    controllers.emplace_back(leg, regressor);
  }
  controllers.emplace_back(scenario.master);
  JointReference reference;
  reference.q = {-1.5, 1.6};
  reference.dq = {0.2, -0.1};
  reference.ddq = {1.0, -2.0};
  Vector2 sum = Vector2::Zero();
  long saturated = 0, ok = 0, non_finite = 0;
  for (const SlidingModeController& controller : controllers) {
    const long count = test::allocations_during([&] {
      for (int i = 0; i < 10000; ++i) {
        // Inside and outside the boundary layer, and every 100th input not finite.
        MeasuredJointState state{{-1.5 + 1e-5 * i, 1.6 - 2e-6 * i}, {0.01 * (i % 7), -0.02}};
        if (i % 100 == 99) state.dq[1] = std::numeric_limits<double>::quiet_NaN();
        const ControllerOutput out = controller.update(state, reference);
        sum += out.torque;
        saturated += out.status == ControllerStatus::saturated ? 1 : 0;
        ok += out.status == ControllerStatus::ok ? 1 : 0;
        non_finite += out.status == ControllerStatus::non_finite_input ? 1 : 0;
      }
    });
    EXPECT_EQ(count, 0) << to_string(controller.parameters().switching) << ", "
                        << to_string(controller.parameters().gain) << " gain";
  }
  EXPECT_TRUE(sum.allFinite());
  // Every regime was exercised.
  EXPECT_GT(saturated, 0);
  EXPECT_GT(ok, 0);
  EXPECT_EQ(non_finite, 7 * 100);
}

}  // namespace
}  // namespace legsync
