// The Prothero-Robinson test problem for stiff integrators, and a fixed-step error harness.
#pragma once

#include <cmath>

#include "legsync/sim/dense_step.hpp"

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

}  // namespace legsync::test
