// RODAS3 (Sandu et al.): order 3 on a non-autonomous problem, L-stability on a very stiff one,
// three evaluations a step under error control with a dense output that follows the solution,
// and the paper scenario, in phase and in anti-phase, against the independent references.
#include "legsync/sim/rodas3.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "prothero.hpp"
#include "reference_comparison.hpp"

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
  const auto runs = test::check_error_control({1e-4, 1e-6, 1e-8},
                                              [](auto&&... arguments) { integrate_rodas3<1>(arguments...); });
  for (const test::AdaptiveRun& run : runs) {
    // f at the start, two stages a step, and f at the end of each accepted step (FSAL).
    EXPECT_EQ(run.stats.rhs_evaluations, 1 + 3 * run.stats.accepted_steps + 2 * run.stats.rejected_steps)
        << run.tolerance;
    EXPECT_EQ(run.stats.jacobian_evaluations, run.stats.accepted_steps) << run.tolerance;
  }
}

/// Checks the largest differences in q and dq from a reference run's timeseries.csv.
void expect_close_to_reference(const std::string& name, double rtol, double atol, double angle_bound,
                               double velocity_bound) {
  const test::ReferenceComparison d = test::compare_with_reference(name, IntegratorKind::rodas3, rtol, atol);
  EXPECT_LT(d.angle, angle_bound) << name << " at rtol " << rtol;
  EXPECT_LT(d.velocity, velocity_bound) << name << " at rtol " << rtol;
}

TEST(Rodas3, PaperScenarioAgreesWithTheIndependentReference) {
  // At rtol 1e-8 the difference is the reference's own (RODAS4 gives the same 1e-9).
  expect_close_to_reference("paper-tight", 1e-8, 1e-10, 1e-8, 1e-6);
  // At the paper's tolerances (rtol 1e-3): measured 5.7e-7 rad and 1.6e-4 rad/s, where
  // Boost.Odeint's Dormand-Prince is 2.2e-6 and 4.1e-4 (legsync bench, docs/performance.md).
  expect_close_to_reference("paper-tight", 1e-3, 1e-6, 1.1e-6, 3e-4);
}

TEST(Rodas3, AntiPhaseStartsEachDelayAtTheMastersStep) {
  // Each multiple of the delay starts a segment whose reference replays the master's past; its
  // first step is the master's step there (simulate). With ode45's first-step rule instead,
  // RODAS3 stepped across the replayed start transient: 7.6e-5 rad at t = 5.01 s. Now measured
  // 2.1e-6 rad (Odeint's dopri5: 1.5e-6, CVODE BDF: 1.7e-4, at the same tolerances).
  expect_close_to_reference("paper-antiphase", 1e-3, 1e-6, 5e-6, 5e-4);
}

}  // namespace
}  // namespace legsync
