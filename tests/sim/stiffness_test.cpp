// The stiffness diagnosis: the paper's slave loop has an eigenvalue near -5900 1/s inside
// its boundary layer; the stability limits follow from it (RK4: 2.785/|lambda|, Euler and a
// held-torque controller: 2/|lambda|), and real RK4 runs on either side of the predicted
// limit behave as predicted.
#include "legsync/sim/stiffness.hpp"

#include <gtest/gtest.h>

#include "legsync/io/scenario_reader.hpp"
#include "legsync/metrics/sync_metrics.hpp"
#include "legsync/sim/simulate.hpp"

namespace legsync {
namespace {

TEST(Stiffness, PaperSlaveIsStiffInsideItsBoundaryLayer) {
  const StiffnessReport path = stiffness_along_path(paper_scenario());
  // The slave's k1 / (Delta H): 1218.36 / 0.05 over an effective inertia of about 4 kg m^2.
  EXPECT_LT(path.fastest_eigenvalue.real(), -5500.0);
  EXPECT_GT(path.fastest_eigenvalue.real(), -6500.0);
  EXPECT_EQ(path.fastest_eigenvalue.imag(), 0.0);
  const double lambda = std::abs(path.fastest_eigenvalue.real());
  // RK4's stability interval on the negative real axis is [-2.7853, 0]; Euler's [-2, 0].
  EXPECT_NEAR(path.rk4_max_step * lambda, 2.7853, 0.01);
  EXPECT_NEAR(path.euler_max_step * lambda, 2.0, 0.01);
  // Holding the torque over a period acts on the stiff mode like an Euler step.
  EXPECT_NEAR(path.sampled_controller_max_period * lambda, 2.0, 0.05);
}

TEST(Stiffness, AlongTheRunAgreesWithAlongThePath) {
  SimulationOptions options;
  options.stiffness_points = 200;
  const SimulationResult run = simulate(paper_scenario(), options);
  ASSERT_TRUE(run.stiffness.has_value());
  EXPECT_NEAR(run.stiffness->fastest_eigenvalue.real(),
              stiffness_along_path(paper_scenario()).fastest_eigenvalue.real(), 300.0);
  EXPECT_GE(run.stiffness->points, 200);
}

std::optional<double> rk4_sync_time_of_joint2(double step) {
  Scenario scenario = paper_scenario();
  scenario.simulation.integrator = IntegratorKind::rk4;
  scenario.simulation.step = step;
  scenario.simulation.output_dt = 0.01;
  const SimulationResult result = simulate(scenario);
  return compute_metrics(result.rows, scenario.sync_tolerance).sync_time[1];
}

TEST(Stiffness, RungeKutta4RunsBehaveAsThePredictedLimitSays) {
  const Scenario scenario = paper_scenario();
  const double limit = stiffness_along_path(scenario).rk4_max_step;
  // Below the limit RK4 reproduces the paper (joint 2 synchronized from the start); at twice
  // the limit the saturation keeps the state bounded, but the slave chatters and joint 2
  // never synchronizes: a silent failure that the warning exists for.
  EXPECT_EQ(rk4_sync_time_of_joint2(0.9 * limit), 0.0);
  EXPECT_EQ(rk4_sync_time_of_joint2(2.2 * limit), std::nullopt);
  Scenario beyond = scenario;
  beyond.simulation.integrator = IntegratorKind::rk4;
  beyond.simulation.step = 2.2 * limit;
  const auto warnings = stability_warnings(beyond, stiffness_along_path(beyond));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("simulation.step"), std::string::npos);
  EXPECT_NE(warnings[0].find("stability limit"), std::string::npos);
  beyond.simulation.step = 0.9 * limit;
  EXPECT_TRUE(stability_warnings(beyond, stiffness_along_path(beyond)).empty());
}

}  // namespace
}  // namespace legsync
