// RODAS3 (Sandu et al.): order 3 on a non-autonomous problem, L-stability on a very stiff one,
// three evaluations a step under error control with a dense output that follows the solution,
// and the paper scenario, in phase and in anti-phase, against the independent references.
#include "legsync/sim/rodas3.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "legsync/io/csv_table.hpp"
#include "legsync/io/scenario_reader.hpp"
#include "legsync/sim/simulate.hpp"
#include "prothero.hpp"

namespace legsync {
namespace {

using test::Prothero;

double fixed_step_error(const Prothero& f, int steps, double t_end) {
  return test::fixed_step_error<Rodas3Step<1>>(
      f, steps, t_end,
      [](const Prothero& system, double t, const StateVector<1>& y, const StateVector<1>& f0,
         const Eigen::Matrix<double, 1, 1>& J, const StateVector<1>& T, double h, Rodas3Step<1>& out,
         DenseStep<1>*,
         IntegratorStatistics& stats) { rodas3_step<1>(system, t, y, f0, J, T, h, out, stats); });
}

TEST(Rodas3, ConvergesWithOrderThreeOnANonAutonomousProblem) {
  const Prothero mild{-1.0};
  EXPECT_NEAR(std::log2(fixed_step_error(mild, 20, 2.0) / fixed_step_error(mild, 40, 2.0)), 3.0, 0.25);
  EXPECT_NEAR(std::log2(fixed_step_error(mild, 40, 2.0) / fixed_step_error(mild, 80, 2.0)), 3.0, 0.2);
}

TEST(Rodas3, StiffProblemAtStepsFarBeyondExplicitStability) {
  const Prothero stiff{-1e6};  // |h lambda| = 1e5 at h = 0.1: stiffly accurate, the error is tiny
  EXPECT_LT(fixed_step_error(stiff, 20, 2.0), 1e-6);
}

TEST(Rodas3, ErrorControlMeetsTheToleranceWithThreeEvaluationsAStep) {
  const Prothero f{-50.0};
  double previous = 1.0;
  for (double tolerance : {1e-4, 1e-6, 1e-8}) {
    IntegratorStatistics stats;
    AdaptiveOptions options;
    options.rtol = tolerance;
    options.atol = tolerance;
    StateVector<1> y(1.0);
    double worst_dense = 0.0, last = 0.0;
    integrate_rodas3<1>(f, y, 0.0, 5.0, options, stats, [&](const DenseStep<1>& step) {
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
    // f at the start, two stages a step, and f at the end of each accepted step (FSAL).
    EXPECT_EQ(stats.rhs_evaluations, 1 + 3 * stats.accepted_steps + 2 * stats.rejected_steps);
    EXPECT_EQ(stats.jacobian_evaluations, stats.accepted_steps);
    previous = error;
  }
}

/// The largest difference in q and dq from a reference run's timeseries.csv.
void expect_close_to_reference(const std::string& name, IntegratorKind integrator, double rtol, double atol,
                               double angle_bound, double velocity_bound) {
  Scenario scenario = read_scenario_file(std::string(LEGSYNC_TEST_DATA) + "/reference/" + name + ".toml");
  scenario.simulation.integrator = integrator;
  scenario.simulation.rtol = rtol;
  scenario.simulation.atol = atol;
  const SimulationResult result = simulate(scenario);
  const CsvTable reference =
      read_csv_table(std::string(LEGSYNC_TEST_DATA) + "/reference/" + name + "/timeseries.csv");
  ASSERT_EQ(reference.rows(), result.rows.size());
  double angle = 0.0, velocity = 0.0;
  const char* names[] = {"qm1", "qm2", "dqm1", "dqm2", "qs1", "qs2", "dqs1", "dqs2"};
  for (std::size_t i = 0; i < reference.rows(); ++i) {
    const OutputRow& r = result.rows[i];
    const double ours[] = {r.qm[0], r.qm[1], r.dqm[0], r.dqm[1], r.qs[0], r.qs[1], r.dqs[0], r.dqs[1]};
    for (int k = 0; k < 8; ++k) {
      const double difference = std::abs(ours[k] - reference.column(names[k])[i]);
      double& worst = (k % 4) < 2 ? angle : velocity;
      worst = std::max(worst, difference);
    }
  }
  EXPECT_LT(angle, angle_bound) << name;
  EXPECT_LT(velocity, velocity_bound) << name;
}

TEST(Rodas3, PaperScenarioAgreesWithTheIndependentReference) {
  // At rtol 1e-8 the difference is the reference's own (RODAS4 gives the same 1e-9).
  expect_close_to_reference("paper-tight", IntegratorKind::rodas3, 1e-8, 1e-10, 1e-8, 1e-6);
  // At the paper's tolerances (rtol 1e-3): measured 5.7e-7 rad and 1.6e-4 rad/s, where
  // Boost.Odeint's Dormand-Prince is 2.2e-6 and 4.1e-4 (legsync bench, docs/performance.md).
  expect_close_to_reference("paper-tight", IntegratorKind::rodas3, 1e-3, 1e-6, 1.1e-6, 3e-4);
}

TEST(Rodas3, AntiPhaseStartsEachDelayAtTheMastersStep) {
  // Each multiple of the delay starts a segment whose reference replays the master's past; its
  // first step is the master's step there (simulate). With ode45's first-step rule instead,
  // RODAS3 stepped across the replayed start transient: 7.6e-5 rad at t = 5.01 s. Now measured
  // 2.1e-6 rad (Odeint's dopri5: 1.5e-6, CVODE BDF: 1.7e-4, at the same tolerances).
  expect_close_to_reference("paper-antiphase", IntegratorKind::rodas3, 1e-3, 1e-6, 5e-6, 5e-4);
}

}  // namespace
}  // namespace legsync
