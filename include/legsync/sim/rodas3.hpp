// An L-stable, stiffly accurate Rosenbrock method of order 3 with a 2nd-order embedded error
// estimate: RODAS3 (Sandu, Verwer, Blom, Spee, Carmichael & Potra, "Benchmarking stiff ODE
// solvers for atmospheric chemistry problems II: Rosenbrock solvers", Atmospheric Environment
// 31, 1997; the coefficients as the Kinetic PreProcessor's Rosenbrock integrators tabulate
// them). Four stages, but its second stage is at the step's start point, where f is known:
// three evaluations of f per step with the next step's f(t + h, y1), which the cubic Hermite
// dense output uses too, against RODAS's six.
//
// The paper scenario's largest step (0.01 s) makes every adaptive method take at least 1500
// steps, most of them at that bound in the sliding layer: there the cost of a step, not the
// order, decides, and a method with half RODAS's evaluations is the cheaper one at an error
// as small as the baselines' (docs/performance.md).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "legsync/sim/dense_step.hpp"
#include "legsync/sim/dormand_prince.hpp"
#include "legsync/sim/integration_error.hpp"
#include "legsync/sim/rosenbrock_matrix.hpp"

namespace legsync {

/// RODAS3 in the transformed form of rodas4.hpp (W = I/(h gamma) - J): stage i solves
/// W g_i = f(t + c_i h, y + sum_j a_ij g_j) + sum_j c_ij g_j / h + d_i h df/dt;
/// y1 = y + 2 g1 + g3 + g4, the last stage's point plus g4, and g4 is the error estimate.
namespace rodas3_coefficients {
inline constexpr double gamma = 0.5;
inline constexpr double d1 = 0.5, d2 = 1.5;  // d3 = d4 = 0
// a21 = 0 and c2 = 0: the second stage's point is (t, y), its f is f0.
inline constexpr double c21 = 4.0;
inline constexpr double a31 = 2.0;  // a32 = 0, c3 = 1
inline constexpr double c31 = 1.0, c32 = -1.0;
inline constexpr double a41 = 2.0, a43 = 1.0;  // a42 = 0, c4 = 1
inline constexpr double c41 = 1.0, c42 = -1.0, c43 = -8.0 / 3.0;
}  // namespace rodas3_coefficients

template <int N>
struct Rodas3Step {
  StateVector<N> y1;     ///< 3rd-order solution at t + h
  StateVector<N> error;  ///< g4: the 3rd minus the embedded 2nd order
};

/// One step of size h from (t, y), given f0 = f(t, y), J = df/dy and T = df/dt at (t, y);
/// two more evaluations of f (at t + h).
template <int N, class System>
void rodas3_step(System& system, double t, const StateVector<N>& y, const StateVector<N>& f0,
                 const Eigen::Matrix<double, N, N>& J, const StateVector<N>& T, double h, Rodas3Step<N>& out,
                 IntegratorStatistics& stats) {
  using namespace rodas3_coefficients;
  using State = StateVector<N>;
  RosenbrockMatrix<N> W;  // I / (gamma h) - J
  W.factor(1.0 / (gamma * h), J);
  const double inverse_h = 1.0 / h;
  const State g1 = W.solve(f0 + (h * d1) * T);
  const State g2 = W.solve(f0 + (h * d2) * T + (c21 * inverse_h) * g1);
  State stage = y + a31 * g1, f;
  system(t + h, stage, f);
  const State g3 = W.solve(f + inverse_h * (c31 * g1 + c32 * g2));
  stage += a43 * g3;  // y + a41 g1 + a43 g3, a41 = a31
  system(t + h, stage, f);
  out.error = W.solve(f + inverse_h * (c41 * g1 + c42 * g2 + c43 * g3));
  out.y1 = stage + out.error;
  stats.rhs_evaluations += 2;
}

/// RODAS3 as a Method of integrate_adaptive: the Jacobian at the start of every step; an
/// accepted step evaluates f at its end at once (the next step's f0 and the end slope of the
/// cubic Hermite dense output, which is 3rd order like the method), so three evaluations a step.
template <int N>
class Rodas3Method {
 public:
  static constexpr double error_exponent = 1.0 / 3.0;
  static constexpr double min_shrink = 0.1;

  template <class System>
  void start(System& system, double t, const StateVector<N>& y, IntegratorStatistics& stats) {
    system(t, y, f0_);
    ++stats.rhs_evaluations;
  }
  template <class System>
  void prepare(System& system, double t, const StateVector<N>& y, IntegratorStatistics& stats) {
    system.linearize(t, y, J_, T_);
    ++stats.jacobian_evaluations;
  }
  template <class System>
  double attempt(System& system, double t, const StateVector<N>& y, double h, DenseStep<N>& dense,
                 IntegratorStatistics& stats, const AdaptiveOptions& options) {
    rodas3_step<N>(system, t, y, f0_, J_, T_, h, step_, stats);
    const double error_norm = dopri5_error_norm(y, step_.y1, step_.error, options);
    // integrate_adaptive accepts exactly the steps with a norm <= 1 (a NaN is refused).
    if (error_norm <= 1.0) {
      system(t + h, step_.y1, f1_);
      ++stats.rhs_evaluations;
      hermite_dense_step<N>(t, h, y, step_.y1, f0_, f1_, dense);
    }
    return error_norm;
  }
  void accept() { f0_ = f1_; }
  [[nodiscard]] const StateVector<N>& solution() const { return step_.y1; }
  [[nodiscard]] const StateVector<N>& derivative() const { return f0_; }

 private:
  StateVector<N> f0_, f1_, T_;
  Eigen::Matrix<double, N, N> J_;
  Rodas3Step<N> step_;
};

/// Integrates y' = system(t, y) from t0 to t_end with RODAS3, calling
/// on_step(const DenseStep<N>&) after every accepted step. The system also provides
/// `linearize(t, y, J, T)`. Step control and failures as integrate_adaptive.
template <int N, class System, class Observer>
void integrate_rodas3(System& system, StateVector<N>& y, double t0, double t_end,
                      const AdaptiveOptions& options, IntegratorStatistics& stats, Observer&& on_step) {
  Rodas3Method<N> method;
  integrate_adaptive<N>(method, system, y, t0, t_end, options, stats, std::forward<Observer>(on_step));
}

}  // namespace legsync
