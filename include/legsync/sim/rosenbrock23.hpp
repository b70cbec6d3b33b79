// An L-stable Rosenbrock method of order 2 with a 3rd-order error estimate, for the stiff
// closed loop: the formula of MATLAB's ode23s (Shampine & Reichelt, "The MATLAB ODE Suite",
// SIAM J. Sci. Comput. 18, 1997), with the same error norm as our dopri5 (ode45's), so rtol
// means the same for both.
//
// Inside the boundary layer the paper's slave loop has an eigenvalue near -k/(Delta beta):
// an explicit method's step is bounded by stability there, not by accuracy. This one's is
// not (L-stable: the stiff modes are damped at any step), so its steps follow the solution.
#pragma once

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "legsync/sim/dense_step.hpp"
#include "legsync/sim/dormand_prince.hpp"
#include "legsync/sim/integration_error.hpp"

namespace legsync {

/// d = 1 / (2 + sqrt 2), e32 = 6 + sqrt 2 (ode23s).
namespace rosenbrock23_coefficients {
inline constexpr double d = 1.0 / (2.0 + std::numbers::sqrt2);
inline constexpr double e32 = 6.0 + std::numbers::sqrt2;
}  // namespace rosenbrock23_coefficients

/// The result of one step.
template <int N>
struct Rosenbrock23Step {
  StateVector<N> y1;     ///< 2nd-order solution at t + h
  StateVector<N> f1;     ///< f(t + h, y1), the next step's f0
  StateVector<N> error;  ///< h/6 (k1 - 2 k2 + k3), the local error estimate
};

/// One step of size h from (t, y), given f0 = f(t, y), the Jacobian J = df/dy and the time
/// derivative T = df/dt at (t, y): W = I - h d J is factored once and solved three times;
/// two evaluations of f. Fills `dense` (the ode23s interpolant) when it is not null.
template <int N, class System>
void rosenbrock23_step(System& system, double t, const StateVector<N>& y, const StateVector<N>& f0,
                       const Eigen::Matrix<double, N, N>& J, const StateVector<N>& T, double h,
                       Rosenbrock23Step<N>& out, DenseStep<N>* dense, IntegratorStatistics& stats) {
  using namespace rosenbrock23_coefficients;
  const Eigen::Matrix<double, N, N> W = Eigen::Matrix<double, N, N>::Identity() - (h * d) * J;
  const Eigen::PartialPivLU<Eigen::Matrix<double, N, N>> lu(W);
  const StateVector<N> k1 = lu.solve(f0 + (h * d) * T);
  StateVector<N> stage = y + (0.5 * h) * k1, f_half;
  system(t + 0.5 * h, stage, f_half);
  const StateVector<N> k2 = lu.solve(f_half - k1) + k1;
  out.y1 = y + h * k2;
  system(t + h, out.y1, out.f1);
  stats.rhs_evaluations += 2;
  const StateVector<N> k3 = lu.solve(out.f1 - e32 * (k2 - f_half) - 2.0 * (k1 - f0) + (h * d) * T);
  out.error = (h / 6.0) * (k1 - 2.0 * k2 + k3);
  if (dense != nullptr) {
    // y(t + theta h) = y + h [theta (1 - theta) k1 + theta (theta - 2d) k2] / (1 - 2d), in
    // DenseStep's form: r1 = h k2, r2 = h (k1 - k2) / (1 - 2d), r3 = r4 = 0.
    dense->t0 = t;
    dense->h = h;
    dense->y0 = y;
    dense->r1 = h * k2;
    dense->r2 = (h / (1.0 - 2.0 * d)) * (k1 - k2);
    dense->r3.setZero();
    dense->r4.setZero();
  }
}

/// Integrates y' = system(t, y) from t0 to t_end with the Rosenbrock 2(3) method, calling
/// on_step(const DenseStep<N>&) after every accepted step. The system also provides
/// `linearize(t, y, J, T)` (the Jacobian df/dy and the time derivative df/dt), evaluated
/// once per accepted step and reused after a rejection. Error control, step-size rules and
/// failures as integrate_dopri5 (ode23s's exponent 1/3 in place of 1/5).
template <int N, class System, class Observer>
void integrate_rosenbrock23(System& system, StateVector<N>& y, double t0, double t_end,
                            const AdaptiveOptions& options, IntegratorStatistics& stats, Observer&& on_step) {
  constexpr double kPower = 1.0 / 3.0;
  const double span = t_end - t0;
  const double max_step = options.max_step > 0.0 ? std::min(options.max_step, span) : 0.1 * span;
  StateVector<N> f0;
  system(t0, y, f0);
  ++stats.rhs_evaluations;
  if (!f0.allFinite() || !y.allFinite()) {
    throw_integration_error("the initial state or its derivative is not finite", t0, y);
  }
  double t = t0;
  double h = options.initial_step;
  if (h <= 0.0) {
    const double threshold = options.atol / options.rtol;
    const double rh = (f0.cwiseAbs().array() / y.cwiseAbs().cwiseMax(threshold).array()).maxCoeff() /
                      (0.8 * std::pow(options.rtol, kPower));
    h = max_step;
    if (h * rh > 1.0) h = 1.0 / rh;
  }
  h = std::min(h, max_step);

  Eigen::Matrix<double, N, N> J;
  StateVector<N> T;
  Rosenbrock23Step<N> step;
  DenseStep<N> dense;
  while (t < t_end) {
    system.linearize(t, y, J, T);
    ++stats.jacobian_evaluations;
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
      rosenbrock23_step<N>(system, t, y, f0, J, T, h, step, &dense, stats);
      error_norm = dopri5_error_norm(y, step.y1, step.error, options);
      if (error_norm <= 1.0) break;  // false for NaN too
      ++stats.rejected_steps;
      if (h <= h_min) {
        throw_integration_error(step.y1.allFinite()
                                    ? "step size underflow: the tolerances cannot be met with a step "
                                      "above 16 eps |t|"
                                    : "the state stopped being finite (the step size fell to 16 eps |t| "
                                      "without a finite step)",
                                t, y);
      }
      last = false;
      if (!failed_before && std::isfinite(error_norm)) {
        h = std::max(h_min, h * std::max(0.5, 0.8 * std::pow(error_norm, -kPower)));
      } else {
        h = std::max(h_min, 0.5 * h);
      }
      failed_before = true;
    }
    ++stats.accepted_steps;
    t = last ? t_end : t + h;
    y = step.y1;
    f0 = step.f1;
    check_step_budget(options, stats, t, y);
    if (!f0.allFinite()) throw_integration_error("the state's derivative stopped being finite", t, y);
    on_step(static_cast<const DenseStep<N>&>(dense));
    if (!failed_before) {
      const double growth = 1.25 * std::pow(error_norm, kPower);
      h = growth > 0.2 ? h / growth : 5.0 * h;
    }
    h = std::min(h, max_step);
  }
}

}  // namespace legsync
