// The controller component (include/legsync/control/controller.hpp): it is the law of
// MODEL.md (sliding_mode_control) on random states, its statuses say what the law did, a
// non-finite input gives a finite, safe torque, and its constructor refuses what the law
// cannot use, naming the parameter.
#include "legsync/control/controller.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "../common/legs.hpp"
#include "legsync/io/scenario_reader.hpp"

namespace legsync {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

SlidingModeParameters constant_gain(Switching switching = Switching::saturation) {
  SlidingModeParameters p;
  p.lambda = {5.0, 4.0};
  p.switching = switching;
  p.boundary_layer = 0.05;
  p.gain = GainType::constant;
  p.k = {120.0, 40.0};
  return p;
}

SlidingModeParameters regressor_gain_parameters(const LegModel& leg, Switching switching) {
  SlidingModeParameters p = constant_gain(switching);
  p.gain = GainType::regressor;
  p.pbar = leg.p().cwiseAbs().array() + 0.5;
  p.xi = 0.1;
  return p;
}

JointReference random_reference(std::mt19937& rng, const Vector2& q, const Vector2& dq) {
  JointReference reference;
  reference.q = q + test::random_vector(rng, 0.2);
  reference.dq = dq + test::random_vector(rng, 0.5);
  reference.ddq = test::random_vector(rng, 3.0);
  return reference;
}

TEST(Controller, EqualsTheLawOnRandomStates) {
  std::mt19937 rng(41);
  for (int legs = 0; legs < 8; ++legs) {
    const LegModel leg = LegModel::from_physical(test::random_leg(rng));
    for (Switching switching : {Switching::sign, Switching::saturation, Switching::tanh}) {
      for (bool regressor : {false, true}) {
        const SlidingModeParameters params =
            regressor ? regressor_gain_parameters(leg, switching) : constant_gain(switching);
        const SlidingModeController controller(leg, params);
        for (int k = 0; k < 200; ++k) {
          const MeasuredJointState state{test::random_vector(rng, 3.0), test::random_vector(rng, 2.0)};
          const JointReference reference = random_reference(rng, state.q, state.dq);
          const ControllerOutput out = controller.update(state, reference);
          const SlidingModeOutput law = sliding_mode_control(params, leg, state.q, state.dq, reference);
          // The same arithmetic in the same order: equal to the last bit.
          EXPECT_EQ(out.torque, law.tau);
          EXPECT_EQ(out.details.tau, law.tau);
          EXPECT_EQ(out.details.error, law.error);
          EXPECT_EQ(out.details.sigma, law.sigma);
          EXPECT_EQ(out.details.gain, law.gain);
          const bool outside = law.sigma.cwiseAbs().maxCoeff() >= params.boundary_layer;
          EXPECT_EQ(out.status, outside ? ControllerStatus::saturated : ControllerStatus::ok);
        }
      }
    }
  }
}

TEST(Controller, FromAScenarioLegIsThatLegsLaw) {
  const Scenario scenario = paper_scenario();
  for (const LegSetup* setup : {&scenario.master, &scenario.slave}) {
    const SlidingModeController controller(*setup);
    EXPECT_EQ(controller.parameters().k, setup->controller.k);
    EXPECT_EQ(controller.leg().p(), setup->leg.p());
    JointReference reference;
    reference.q = setup->initial_q + Vector2(0.001, -0.002);
    const MeasuredJointState state{setup->initial_q, setup->initial_dq};
    const ControllerOutput out = controller.update(state, reference);
    EXPECT_EQ(out.torque,
              sliding_mode_control(setup->controller, setup->leg, state.q, state.dq, reference).tau);
  }
}

TEST(Controller, StatusOkInsideTheBoundaryLayerSaturatedOutside) {
  const LegModel leg = LegModel::from_physical(test::paper_master());
  const SlidingModeController controller(leg, constant_gain());
  JointReference reference;
  reference.q = {-1.5, 1.5};
  // sigma = de + Lambda e = Lambda e with zero velocities: e = 0.001 gives sigma = 0.005, 0.004.
  const MeasuredJointState inside{reference.q - Vector2(0.001, 0.001), Vector2::Zero()};
  const ControllerOutput ok = controller.update(inside, reference);
  EXPECT_EQ(ok.status, ControllerStatus::ok);
  EXPECT_NEAR(ok.torque[0], 120.0 * 0.005 / 0.05, 1e-9);
  EXPECT_NEAR(ok.torque[1], 40.0 * 0.004 / 0.05, 1e-9);

  // Joint 2 alone beyond the layer: its torque at the gain limit, the status saturated.
  const MeasuredJointState outside{reference.q - Vector2(0.001, -0.1), Vector2::Zero()};
  const ControllerOutput saturated = controller.update(outside, reference);
  EXPECT_EQ(saturated.status, ControllerStatus::saturated);
  EXPECT_NEAR(saturated.torque[0], 120.0 * 0.005 / 0.05, 1e-9);
  EXPECT_EQ(saturated.torque[1], -40.0);
  EXPECT_EQ(to_string(ControllerStatus::saturated), "saturated");
}

TEST(Controller, NonFiniteInputGivesZeroTorqueAndItsStatus) {
  const LegModel leg = LegModel::from_physical(test::paper_slave());
  for (bool regressor : {false, true}) {
    const SlidingModeController controller(
        leg, regressor ? regressor_gain_parameters(leg, Switching::saturation) : constant_gain());
    const MeasuredJointState good{{-1.5, 1.6}, {0.1, -0.1}};
    JointReference reference;
    reference.q = {-1.49, 1.61};
    for (double bad : {kNaN, kInf, -kInf}) {
      for (int slot = 0; slot < 10; ++slot) {
        MeasuredJointState state = good;
        JointReference ref = reference;
        double* const values[10] = {&state.q[0], &state.q[1], &state.dq[0], &state.dq[1], &ref.q[0],
                                    &ref.q[1],   &ref.dq[0],  &ref.dq[1],   &ref.ddq[0],  &ref.ddq[1]};
        *values[slot] = bad;
        const ControllerOutput out = controller.update(state, ref);
        EXPECT_EQ(out.status, ControllerStatus::non_finite_input) << "slot " << slot << " = " << bad;
        EXPECT_TRUE(out.torque.allFinite());
        EXPECT_EQ(out.torque, Vector2::Zero());
        EXPECT_TRUE(out.details.sigma.allFinite());
      }
    }
    EXPECT_NE(controller.update(good, reference).status, ControllerStatus::non_finite_input);
  }
}

TEST(Controller, OverflowInTheLawGivesZeroTorqueAndItsStatus) {
  // Finite but absurd velocities overflow the regressor gain (dq^2 ~ 1e320).
  const LegModel leg = LegModel::from_physical(test::paper_slave());
  const SlidingModeController controller(leg, regressor_gain_parameters(leg, Switching::saturation));
  const MeasuredJointState state{{-1.5, 1.6}, {1e160, 1e160}};
  JointReference reference;
  reference.dq = {-1e160, -1e160};
  const ControllerOutput out = controller.update(state, reference);
  EXPECT_EQ(out.status, ControllerStatus::non_finite_output);
  EXPECT_EQ(out.torque, Vector2::Zero());
}

TEST(Controller, RefusesWhatTheLawCannotUseNamingTheParameter) {
  const LegModel leg = LegModel::from_physical(test::paper_master());
  const auto refusal = [&](const SlidingModeParameters& p) -> std::string {
    try {
      const SlidingModeController controller(leg, p);
    } catch (const ControllerParameterError& error) {
      EXPECT_NE(std::string(error.what()).find(error.parameter()), std::string::npos) << error.what();
      return error.parameter();
    }
    return "(accepted)";
  };
  SlidingModeParameters p = constant_gain();
  EXPECT_EQ(refusal(p), "(accepted)");
  p.lambda[1] = 0.0;
  EXPECT_EQ(refusal(p), "lambda[1]");
  p = constant_gain();
  p.lambda[0] = kNaN;
  EXPECT_EQ(refusal(p), "lambda[0]");
  p = constant_gain();
  p.boundary_layer = -0.05;
  EXPECT_EQ(refusal(p), "boundary_layer");
  p = constant_gain(Switching::sign);
  p.boundary_layer = 0.0;
  EXPECT_EQ(refusal(p), "boundary_layer");
  p = constant_gain();
  p.k[1] = kInf;
  EXPECT_EQ(refusal(p), "k[1]");
  p = constant_gain();
  p.k[0] = 0.0;
  EXPECT_EQ(refusal(p), "k[0]");
  p = constant_gain();
  p.switching = static_cast<Switching>(7);
  EXPECT_EQ(refusal(p), "switching");
  p = constant_gain();
  p.gain = static_cast<GainType>(9);
  EXPECT_EQ(refusal(p), "gain");
  p = regressor_gain_parameters(leg, Switching::tanh);
  EXPECT_EQ(refusal(p), "(accepted)");
  p.k = {0.0, 0.0};  // not used by the regressor gain
  EXPECT_EQ(refusal(p), "(accepted)");
  p.pbar[2] = -1.0;
  EXPECT_EQ(refusal(p), "pbar[2]");
  p = regressor_gain_parameters(leg, Switching::tanh);
  p.xi = kNaN;
  EXPECT_EQ(refusal(p), "xi");
  // A std::invalid_argument, as loading and validating errors are.
  p = constant_gain();
  p.k[0] = -1.0;
  EXPECT_THROW(SlidingModeController(leg, p), std::invalid_argument);
}

}  // namespace
}  // namespace legsync
