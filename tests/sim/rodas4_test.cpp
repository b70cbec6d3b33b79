// RODAS 4(3): order 4 on a non-autonomous problem (where a wrong time-derivative
// coefficient shows: Boost.Odeint's table has d4 = +0.0362 and drops to order 1 here),
// L-stability on a very stiff one, error control, and the paper scenario against the
// independent reference.
#include "legsync/sim/rodas4.hpp"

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
  return test::fixed_step_error<Rodas4Step<1>>(f, steps, t_end,
                                               [](auto&&... arguments) { rodas4_step<1>(arguments...); });
}

TEST(Rodas4, ConvergesWithOrderFourOnANonAutonomousProblem) {
  const Prothero mild{-1.0};
  EXPECT_NEAR(std::log2(fixed_step_error(mild, 20, 2.0) / fixed_step_error(mild, 40, 2.0)), 4.0, 0.25);
}

TEST(Rodas4, StiffProblemAtStepsFarBeyondExplicitStability) {
  const Prothero stiff{-1e6};  // |h lambda| = 1e5 at h = 0.1
  EXPECT_LT(fixed_step_error(stiff, 20, 2.0), 1e-6);
}

TEST(Rodas4, ErrorControlMeetsTheToleranceAndDenseOutputFollows) {
  const Prothero f{-50.0};
  double previous = 1.0;
  for (double tolerance : {1e-4, 1e-6, 1e-8}) {
    IntegratorStatistics stats;
    AdaptiveOptions options;
    options.rtol = tolerance;
    options.atol = tolerance;
    StateVector<1> y(1.0);
    double worst_dense = 0.0, last = 0.0;
    integrate_rodas4<1>(f, y, 0.0, 5.0, options, stats, [&](const DenseStep<1>& step) {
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
    EXPECT_EQ(stats.rhs_evaluations, 6 * stats.accepted_steps + 5 * stats.rejected_steps);
    previous = error;
  }
}

TEST(Rodas4, PaperScenarioAgreesWithTheIndependentReference) {
  Scenario scenario = read_scenario_file(std::string(LEGSYNC_TEST_DATA) + "/reference/paper-tight.toml");
  scenario.simulation.integrator = IntegratorKind::rodas4;
  scenario.simulation.rtol = 1e-8;
  scenario.simulation.atol = 1e-10;
  const SimulationResult result = simulate(scenario);
  const CsvTable reference =
      read_csv_table(std::string(LEGSYNC_TEST_DATA) + "/reference/paper-tight/timeseries.csv");
  ASSERT_EQ(reference.rows(), result.rows.size());
  double worst = 0.0;
  const char* names[] = {"qm1", "qm2", "dqm1", "dqm2", "qs1", "qs2", "dqs1", "dqs2"};
  for (std::size_t i = 0; i < reference.rows(); ++i) {
    const OutputRow& r = result.rows[i];
    const double ours[] = {r.qm[0], r.qm[1], r.dqm[0], r.dqm[1], r.qs[0], r.qs[1], r.dqs[0], r.dqs[1]};
    for (int k = 0; k < 8; ++k) worst = std::max(worst, std::abs(ours[k] - reference.column(names[k])[i]));
  }
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace legsync
