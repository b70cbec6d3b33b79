// The Prothero-Robinson test problem for stiff integrators, a fixed-step error harness, and
// the error-control check every adaptive stiff integrator's test runs.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <vector>

#include "legsync/sim/dense_step.hpp"
#include "legsync/sim/dormand_prince.hpp"  // AdaptiveOptions

namespace legsync::test {

/// y' = lambda (y - cos t) - sin t, y(0) = 1: y = cos t for every lambda; lambda = -1e6 is
/// as stiff as it gets, lambda = -1 is not stiff at all; non-autonomous, so a method's
/// handling of df/dt shows.
struct Prothero {
  double lambda;
  void operator()(double t, const StateVector<1>& y, StateVector<1>& dy) const {
    dy[0] = lambda * (y[0] - std::cos(t)) - std::sin(t);
  }
  void linearize(double t, const StateVector<1>&, Eigen::Matrix<double, 1, 1>& J, StateVector<1>& T) const {
    J(0, 0) = lambda;
    T[0] = lambda * std::sin(t) - std::cos(t);
  }
};

/// |y(t_end) - cos t_end| after `steps` equal steps of a Rosenbrock-type `step_function`
/// (system, t, y, f0, J, T, h, out, dense, stats) whose result has a member y1.
template <class StepResult, class StepFunction>
double fixed_step_error(const Prothero& f, int steps, double t_end, StepFunction&& step_function) {
  IntegratorStatistics stats;
  StateVector<1> y(1.0), f0, T;
  Eigen::Matrix<double, 1, 1> J;
  StepResult step;
  const double h = t_end / steps;
  for (int n = 0; n < steps; ++n) {
    f(n * h, y, f0);
    f.linearize(n * h, y, J, T);
    step_function(f, n * h, y, f0, J, T, h, step, nullptr, stats);
    y = step.y1;
  }
  return std::abs(y[0] - std::cos(t_end));
}

/// One adaptive run of check_error_control: its tolerance (rtol = atol) and counts.
struct AdaptiveRun {
  double tolerance = 0.0;
  IntegratorStatistics stats;
};

/// Integrates Prothero{-50} (y = cos t) over [0, 5] with `integrate` (called as an
/// integrate_* function: system, y, t0, t1, options, stats, observer) at each tolerance, in
/// decreasing order, and checks what any error control must give: dense steps that follow
/// each other from 0 to exactly 5, an end value and a dense output (at a quarter, half and
/// three quarters of every step) within 10 times the tolerance, and an error that falls with
/// the tolerance. Returns the runs, for the method's own counts.
template <class Integrate>
std::vector<AdaptiveRun> check_error_control(std::initializer_list<double> tolerances,
                                             Integrate&& integrate) {
  const Prothero f{-50.0};
  std::vector<AdaptiveRun> runs;
  double previous = 1.0;
  for (double tolerance : tolerances) {
    SCOPED_TRACE(tolerance);
    AdaptiveRun run;
    run.tolerance = tolerance;
    AdaptiveOptions options;
    options.rtol = tolerance;
    options.atol = tolerance;
    StateVector<1> y(1.0);
    double worst_dense = 0.0, last = 0.0;
    integrate(f, y, 0.0, 5.0, options, run.stats, [&](const DenseStep<1>& step) {
      EXPECT_DOUBLE_EQ(step.t0, last);
      last = step.t1();
      for (double theta : {0.25, 0.5, 0.75}) {
        const double t = step.t0 + theta * step.h;
        worst_dense = std::max(worst_dense, std::abs(step(t)[0] - std::cos(t)));
      }
    });
    EXPECT_DOUBLE_EQ(last, 5.0);
    const double error = std::abs(y[0] - std::cos(5.0));
    EXPECT_LT(error, 10.0 * tolerance);
    EXPECT_LT(worst_dense, 10.0 * tolerance);
    EXPECT_LT(error, previous);
    previous = error;
    runs.push_back(run);
  }
  return runs;
}

}  // namespace legsync::test
