// Adaptive Dormand-Prince 5(4) with ode45's error control and a 4th-order dense output.
//
// The tableau is Dormand & Prince (1980); the continuous extension and its coefficients
// are Hairer, Norsett & Wanner, "Solving ODEs I", II.6 (dopri5). Error control follows
// MATLAB's ode45 so that rtol means what it means there: the error of each component is
// measured against max(rtol max(|y|, |y_new|), atol), the largest of them must be <= 1, and
// steps grow by at most 5x and shrink by at most 10x (ode45's rules; see integrate_dopri5).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "legsync/sim/dense_step.hpp"
#include "legsync/sim/integration_error.hpp"

namespace legsync {

/// The Butcher tableau of Dormand-Prince 5(4), and the dense-output weights.
namespace dopri5_tableau {
inline constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
inline constexpr double a21 = 1.0 / 5;
inline constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
inline constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
inline constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
inline constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                        a65 = -5103.0 / 18656;
// 5th-order weights b (= row 7 of A: first same as last).
inline constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784,
                        b6 = 11.0 / 84;
// e = b - bhat, bhat the embedded 4th-order weights (b7 = 0, bhat7 = 1/40).
inline constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                        e6 = 22.0 / 525, e7 = -1.0 / 40;
// Dense output (Hairer's dopri5 "d" coefficients).
inline constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                        d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                        d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
}  // namespace dopri5_tableau

/// The result of one Dormand-Prince step.
template <int N>
struct Dopri5Step {
  StateVector<N> y1;     ///< 5th-order solution at t + h
  StateVector<N> k7;     ///< f(t + h, y1), the next step's k1 (FSAL)
  StateVector<N> error;  ///< y1 - yhat1, the local error estimate
};

/// One step of size h from (t, y) with k1 = f(t, y); six evaluations of f. Fills `dense`
/// with the step's continuous extension when it is not null.
template <int N, class System>
void dopri5_step(System& system, double t, const StateVector<N>& y, const StateVector<N>& k1, double h,
                 Dopri5Step<N>& out, DenseStep<N>* dense, IntegratorStatistics& stats) {
  using namespace dopri5_tableau;
  StateVector<N> k2, k3, k4, k5, k6, stage;
  stage = y + h * a21 * k1;
  system(t + c2 * h, stage, k2);
  stage = y + h * (a31 * k1 + a32 * k2);
  system(t + c3 * h, stage, k3);
  stage = y + h * (a41 * k1 + a42 * k2 + a43 * k3);
  system(t + c4 * h, stage, k4);
  stage = y + h * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4);
  system(t + c5 * h, stage, k5);
  stage = y + h * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5);
  system(t + h, stage, k6);
  out.y1 = y + h * (b1 * k1 + b3 * k3 + b4 * k4 + b5 * k5 + b6 * k6);
  system(t + h, out.y1, out.k7);
  stats.rhs_evaluations += 6;
  out.error = h * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * out.k7);
  if (dense != nullptr) {
    dense->t0 = t;
    dense->h = h;
    dense->y0 = y;
    dense->r1 = out.y1 - y;
    dense->r2 = h * k1 - dense->r1;
    dense->r3 = dense->r1 - h * out.k7 - dense->r2;
    dense->r4 = h * (d1 * k1 + d3 * k3 + d4 * k4 + d5 * k5 + d6 * k6 + d7 * out.k7);
  }
}

/// Tolerances and limits of an adaptive integration.
struct AdaptiveOptions {
  double rtol = 1e-3;  ///< relative tolerance (ode45's RelTol)
  double atol = 1e-6;  ///< absolute tolerance (ode45's AbsTol), in the state's units
  /// Largest step, s; 0 means ode45's default, a tenth of the interval.
  double max_step = 0.0;
  /// First step, s; 0 means ode45's estimate from f(t0, y0).
  double initial_step = 0.0;
  /// Accepted steps before the integration gives up (IntegrationError), counted over the
  /// statistics passed in; 0 means no limit.
  long max_steps = 0;
};

/// error_norm^power for the step-size rules: std::cbrt for 1/3 (rosenbrock23, rodas3), two
/// square roots for 1/4 (rodas4), std::pow otherwise; cbrt and sqrt are exact or correctly
/// rounded to within an ulp, and cheaper than pow, which every step calls.
template <class Method>
[[nodiscard]] double error_power(double error_norm) noexcept {
  constexpr double power = Method::error_exponent;
  if constexpr (power == 1.0 / 3.0) {
    return std::cbrt(error_norm);
  } else if constexpr (power == 0.25) {
    return std::sqrt(std::sqrt(error_norm));
  } else {
    return std::pow(error_norm, power);
  }
}

/// Throws IntegrationError when `stats` has reached `options.max_steps`.
template <class Vector>
void check_step_budget(const AdaptiveOptions& options, const IntegratorStatistics& stats, double t,
                       const Vector& y) {
  if (options.max_steps > 0 && stats.accepted_steps >= options.max_steps) {
    throw_integration_error("gave up after " + std::to_string(stats.accepted_steps) +
                                " accepted steps (the step size collapsed: a discontinuous law such as "
                                "`sign` switching at a tight tolerance? try saturation or a looser rtol)",
                            t, y);
  }
}

/// ode45's error norm: max_i |error_i| / max(rtol max(|y_i|, |y1_i|), atol).
template <int N>
[[nodiscard]] double dopri5_error_norm(const StateVector<N>& y, const StateVector<N>& y1,
                                       const StateVector<N>& error, const AdaptiveOptions& options) {
  const auto scale = (options.rtol * y.cwiseAbs().cwiseMax(y1.cwiseAbs())).cwiseMax(options.atol);
  return (error.cwiseAbs().array() / scale.array()).maxCoeff();
}

/// The step-size driver shared by the adaptive methods (dopri5, rosenbrock23, rodas4), with
/// ode45's rules: the first step from f(t0, y0); a step is accepted when the error norm is
/// <= 1; after a first rejection the step shrinks by max(min_shrink, 0.8 err^-p), after
/// more by half; after an accepted step with no rejection it grows by 1 / (1.25 err^p), at
/// most 5x; a step that nearly reaches t_end is stretched to land on it. `Method` supplies:
///   static constexpr double error_exponent (p) and min_shrink;
///   start(system, t0, y0, stats): f(t0, y0), available as derivative();
///   prepare(system, t, y, stats): once per step, before its attempts (e.g. a Jacobian);
///   attempt(system, t, y, h, dense, stats) -> error norm, its solution in solution();
///   accept(): the accepted attempt becomes the new start (derivative() at it, when known).
/// Throws IntegrationError with the time and state on a non-finite state, a step below
/// 16 eps |t| (ode45's limit), or more than options.max_steps accepted steps.
template <int N, class Method, class System, class Observer>
void integrate_adaptive(Method& method, System& system, StateVector<N>& y, double t0, double t_end,
                        const AdaptiveOptions& options, IntegratorStatistics& stats, Observer&& on_step) {
  const double power = Method::error_exponent;
  const double span = t_end - t0;
  const double max_step = options.max_step > 0.0 ? std::min(options.max_step, span) : 0.1 * span;
  method.start(system, t0, y, stats);
  if (!method.derivative().allFinite() || !y.allFinite()) {
    throw_integration_error("the initial state or its derivative is not finite", t0, y);
  }
  double t = t0;
  double h = options.initial_step;
  if (h <= 0.0) {
    // ode45's first step: rh bounds the relative rate of change of y.
    const double threshold = options.atol / options.rtol;
    const double rh =
        (method.derivative().cwiseAbs().array() / y.cwiseAbs().cwiseMax(threshold).array()).maxCoeff() /
        (0.8 * std::pow(options.rtol, power));
    h = max_step;
    if (h * rh > 1.0) h = 1.0 / rh;
  }
  h = std::min(h, max_step);

  DenseStep<N> dense;
  while (t < t_end) {
    method.prepare(system, t, y, stats);
    const double h_min = 16.0 * std::numeric_limits<double>::epsilon() * std::abs(t);
    h = std::max(h, h_min);
    bool last = false;
    if (1.1 * h >= t_end - t) {
      h = t_end - t;
      last = true;
    }
    bool failed_before = false;
    double error_norm = 0.0;
    for (;;) {
      error_norm = method.attempt(system, t, y, h, dense, stats, options);
      if (error_norm <= 1.0) break;  // also false for NaN: a non-finite step is refused
      ++stats.rejected_steps;
      if (h <= h_min) {
        throw_integration_error(method.solution().allFinite()
                                    ? "step size underflow: the tolerances cannot be met with a step "
                                      "above 16 eps |t|"
                                    : "the state stopped being finite (the step size fell to 16 eps |t| "
                                      "without a finite step)",
                                t, y);
      }
      last = false;
      if (!failed_before && std::isfinite(error_norm)) {
        h = std::max(h_min, h * std::max(Method::min_shrink, 0.8 / error_power<Method>(error_norm)));
      } else {
        h = std::max(h_min, 0.5 * h);
      }
      failed_before = true;
    }
    ++stats.accepted_steps;
    t = last ? t_end : t + h;
    y = method.solution();
    method.accept();
    check_step_budget(options, stats, t, y);
    if (!y.allFinite() || !method.derivative().allFinite()) {
      throw_integration_error("the state or its derivative stopped being finite", t, y);
    }
    on_step(static_cast<const DenseStep<N>&>(dense));
    if (!failed_before) {
      const double growth = 1.25 * error_power<Method>(error_norm);
      h = growth > 0.2 ? h / growth : 5.0 * h;
    }
    h = std::min(h, max_step);
  }
}

/// Dormand-Prince 5(4) as a Method of integrate_adaptive: FSAL, six evaluations a step.
template <int N>
class Dopri5Method {
 public:
  static constexpr double error_exponent = 1.0 / 5.0;
  static constexpr double min_shrink = 0.1;

  template <class System>
  void start(System& system, double t, const StateVector<N>& y, IntegratorStatistics& stats) {
    system(t, y, k1_);
    ++stats.rhs_evaluations;
  }
  template <class System>
  void prepare(System&, double, const StateVector<N>&, IntegratorStatistics&) {}
  template <class System>
  double attempt(System& system, double t, const StateVector<N>& y, double h, DenseStep<N>& dense,
                 IntegratorStatistics& stats, const AdaptiveOptions& options) {
    dopri5_step(system, t, y, k1_, h, step_, &dense, stats);
    return dopri5_error_norm(y, step_.y1, step_.error, options);
  }
  void accept() { k1_ = step_.k7; }
  [[nodiscard]] const StateVector<N>& solution() const { return step_.y1; }
  [[nodiscard]] const StateVector<N>& derivative() const { return k1_; }

 private:
  StateVector<N> k1_;
  Dopri5Step<N> step_;
};

/// Integrates y' = system(t, y) from t0 to t_end (> t0) with Dormand-Prince 5(4), calling
/// on_step(const DenseStep<N>&) after every accepted step. y holds y(t0) on entry and
/// y(t_end) on return; the last step ends at t_end exactly. Step control and failures as
/// integrate_adaptive.
template <int N, class System, class Observer>
void integrate_dopri5(System& system, StateVector<N>& y, double t0, double t_end,
                      const AdaptiveOptions& options, IntegratorStatistics& stats, Observer&& on_step) {
  Dopri5Method<N> method;
  integrate_adaptive<N>(method, system, y, t0, t_end, options, stats, std::forward<Observer>(on_step));
}

}  // namespace legsync
