// RODAS 4(3): order 4 on a non-autonomous problem (where a wrong time-derivative
// coefficient shows: Boost.Odeint's table has d4 = +0.0362 and drops to order 1 here),
// L-stability on a very stiff one, error control, and the paper scenario against the
// independent reference.
#include "legsync/sim/rodas4.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "prothero.hpp"
#include "reference_comparison.hpp"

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
  const auto runs = test::check_error_control({1e-4, 1e-6, 1e-8},
                                              [](auto&&... arguments) { integrate_rodas4<1>(arguments...); });
  for (const test::AdaptiveRun& run : runs) {
    EXPECT_EQ(run.stats.rhs_evaluations, 6 * run.stats.accepted_steps + 5 * run.stats.rejected_steps)
        << run.tolerance;
  }
}

TEST(Rodas4, PaperScenarioAgreesWithTheIndependentReference) {
  const test::ReferenceComparison d =
      test::compare_with_reference("paper-tight", IntegratorKind::rodas4, 1e-8, 1e-10);
  EXPECT_LT(std::max(d.angle, d.velocity), 1e-6);
}

}  // namespace
}  // namespace legsync
