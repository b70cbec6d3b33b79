// The classic fixed-step Runge-Kutta 4 with a cubic Hermite dense output.
#pragma once

#include <cmath>

#include "legsync/sim/dense_step.hpp"
#include "legsync/sim/integration_error.hpp"

namespace legsync {

/// One RK4 step of size h from (t, y) with k1 = f(t, y); three evaluations of f besides k1.
template <int N, class System>
void rk4_step(System& system, double t, const StateVector<N>& y, const StateVector<N>& k1, double h,
              StateVector<N>& y1, IntegratorStatistics& stats) {
  StateVector<N> k2, k3, k4, stage;
  stage = y + 0.5 * h * k1;
  system(t + 0.5 * h, stage, k2);
  stage = y + 0.5 * h * k2;
  system(t + 0.5 * h, stage, k3);
  stage = y + h * k3;
  system(t + h, stage, k4);
  stats.rhs_evaluations += 3;
  y1 = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

/// The number of steps that cover `span` with steps of `step`: span/step when that is a
/// whole number (to rounding), else one more with a shorter last step.
[[nodiscard]] inline long fixed_step_count(double span, double step) noexcept {
  const double ratio = span / step;
  const double nearest = std::round(ratio);
  if (nearest >= 1.0 && std::abs(ratio - nearest) <= 1e-9 * nearest) return static_cast<long>(nearest);
  return static_cast<long>(std::ceil(ratio));
}

/// Integrates y' = system(t, y) from t0 to t_end with RK4 steps of `step` (the last one
/// shortened to end at t_end exactly), calling on_step(const DenseStep<N>&) after each; the
/// dense output is the cubic Hermite interpolant of the step's end values and slopes
/// (f(t1, y1) is the next step's k1, so it costs nothing extra). Throws IntegrationError
/// when the state stops being finite.
template <int N, class System, class Observer>
void integrate_rk4(System& system, StateVector<N>& y, double t0, double t_end, double step,
                   IntegratorStatistics& stats, Observer&& on_step) {
  const long count = fixed_step_count(t_end - t0, step);
  StateVector<N> k1, k_next, y1;
  system(t0, y, k1);
  ++stats.rhs_evaluations;
  if (!k1.allFinite() || !y.allFinite())
    throw_integration_error("the initial state or its derivative is not finite", t0, y);
  DenseStep<N> dense;
  double t = t0;
  for (long n = 1; n <= count; ++n) {
    const double t_next = n == count ? t_end : t0 + static_cast<double>(n) * step;
    const double h = t_next - t;
    rk4_step(system, t, y, k1, h, y1, stats);
    system(t_next, y1, k_next);
    ++stats.rhs_evaluations;
    if (!y1.allFinite() || !k_next.allFinite()) {
      throw_integration_error("the state stopped being finite (is the step beyond the stability limit?)", t,
                              y);
    }
    hermite_dense_step<N>(t, h, y, y1, k1, k_next, dense);
    ++stats.accepted_steps;
    y = y1;
    k1 = k_next;
    t = t_next;
    on_step(static_cast<const DenseStep<N>&>(dense));
  }
}

}  // namespace legsync
