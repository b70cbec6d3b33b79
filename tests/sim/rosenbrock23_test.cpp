// Rosenbrock 2(3) (ode23s's formula): order 2, L-stability on a very stiff problem, error
// control that meets the tolerance, and the paper scenario against the independent reference.
#include "legsync/sim/rosenbrock23.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "prothero.hpp"
#include "reference_comparison.hpp"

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
  (void)test::check_error_control({1e-3, 1e-5, 1e-7},
                                  [](auto&&... arguments) { integrate_rosenbrock23<1>(arguments...); });
}

TEST(Rosenbrock23, PaperScenarioAgreesWithTheIndependentReference) {
  // The stiff case this method is for: at rtol 1e-7 it must agree with the tight reference
  // (scipy RK45 at 1e-8) to 1e-5 rad, rad/s.
  const test::ReferenceComparison d =
      test::compare_with_reference("paper-tight", IntegratorKind::rosenbrock23, 1e-7, 1e-9);
  EXPECT_LT(std::max(d.angle, d.velocity), 1e-5);
  EXPECT_GT(d.statistics.jacobian_evaluations, 0);
}

}  // namespace
}  // namespace legsync
