// Rosenbrock 2(3) (ode23s's formula): order 2, L-stability on a very stiff problem, error
// control that meets the tolerance, and the paper scenario against the independent reference.
#include "legsync/sim/rosenbrock23.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "legsync/io/csv_table.hpp"
#include "legsync/io/scenario_reader.hpp"
#include "legsync/sim/simulate.hpp"
#include "prothero.hpp"

namespace legsync {
namespace {

using test::Prothero;

double fixed_step_error(const Prothero& f, int steps, double t_end) {
  return test::fixed_step_error<Rosenbrock23Step<1>>(
      f, steps, t_end, [](auto&&... arguments) { rosenbrock23_step<1>(arguments...); });
}

TEST(Rosenbrock23, ConvergesWithOrderTwo) {
  const Prothero mild{-1.0};
  EXPECT_NEAR(std::log2(fixed_step_error(mild, 40, 2.0) / fixed_step_error(mild, 80, 2.0)), 2.0, 0.15);
}

TEST(Rosenbrock23, StableAndAccurateFarBeyondAnyExplicitStabilityLimit) {
  // h lambda = -1e5: an explicit Runge-Kutta method explodes at once (its stability limit is
  // |h lambda| < 3, h < 3e-6 here); an L-stable method damps the stiff mode and follows
  // cos t with an error of order h^2 (3.3e-4 at h = 0.1).
  const Prothero stiff{-1e6};
  EXPECT_LT(fixed_step_error(stiff, 20, 2.0), 1e-3);
  EXPECT_LT(fixed_step_error(stiff, 40, 2.0), 0.3 * fixed_step_error(stiff, 20, 2.0));
  // The adaptive run: thousands of steps where an explicit method needs millions.
  IntegratorStatistics stats;
  AdaptiveOptions options;
  options.rtol = 1e-6;
  options.atol = 1e-8;
  StateVector<1> y(1.0);
  integrate_rosenbrock23<1>(stiff, y, 0.0, 10.0, options, stats, [](const DenseStep<1>&) {});
  EXPECT_NEAR(y[0], std::cos(10.0), 1e-5);
  EXPECT_LT(stats.accepted_steps, 20000);
  EXPECT_EQ(stats.jacobian_evaluations, stats.accepted_steps);
}

TEST(Rosenbrock23, ErrorControlMeetsTheTolerance) {
  const Prothero f{-50.0};
  double previous = 1.0;
  for (double tolerance : {1e-3, 1e-5, 1e-7}) {
    IntegratorStatistics stats;
    AdaptiveOptions options;
    options.rtol = tolerance;
    options.atol = tolerance;
    StateVector<1> y(1.0);
    double worst_dense = 0.0, last = 0.0;
    integrate_rosenbrock23<1>(f, y, 0.0, 5.0, options, stats, [&](const DenseStep<1>& step) {
      EXPECT_DOUBLE_EQ(step.t0, last);
      last = step.t1();
      for (double theta : {0.25, 0.5, 0.75}) {
        const double t = step.t0 + theta * step.h;
        worst_dense = std::max(worst_dense, std::abs(step(t)[0] - std::cos(t)));
      }
    });
    EXPECT_DOUBLE_EQ(last, 5.0);
    const double error = std::abs(y[0] - std::cos(5.0));
    EXPECT_LT(error, 10.0 * tolerance) << tolerance;
    EXPECT_LT(worst_dense, 10.0 * tolerance) << tolerance;
    EXPECT_LT(error, previous);
    previous = error;
  }
}

TEST(Rosenbrock23, PaperScenarioAgreesWithTheIndependentReference) {
  // The stiff case this method is for: at rtol 1e-7 it must agree with the tight reference
  // (scipy RK45 at 1e-8) to 1e-5 rad, rad/s, and synchronize at the same time.
  Scenario scenario = read_scenario_file(std::string(LEGSYNC_TEST_DATA) + "/reference/paper-tight.toml");
  scenario.simulation.integrator = IntegratorKind::rosenbrock23;
  scenario.simulation.rtol = 1e-7;
  scenario.simulation.atol = 1e-9;
  const SimulationResult result = simulate(scenario);
  const CsvTable reference =
      read_csv_table(std::string(LEGSYNC_TEST_DATA) + "/reference/paper-tight/timeseries.csv");
  ASSERT_EQ(reference.rows(), result.rows.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < reference.rows(); ++i) {
    const OutputRow& r = result.rows[i];
    const double ours[] = {r.qm[0], r.qm[1], r.dqm[0], r.dqm[1], r.qs[0], r.qs[1], r.dqs[0], r.dqs[1]};
    const char* names[] = {"qm1", "qm2", "dqm1", "dqm2", "qs1", "qs2", "dqs1", "dqs2"};
    for (int k = 0; k < 8; ++k) worst = std::max(worst, std::abs(ours[k] - reference.column(names[k])[i]));
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(result.statistics.jacobian_evaluations, 0);
}

}  // namespace
}  // namespace legsync
