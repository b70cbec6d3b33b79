// One accepted integrator step with its continuous extension (dense output).
#pragma once

#include <Eigen/Core>

namespace legsync {

template <int N>
using StateVector = Eigen::Matrix<double, N, 1>;

/// The interpolant of one step over [t0, t0 + h], in Hairer's form
///   y(t0 + theta h) = y0 + theta (r1 + (1 - theta) (r2 + theta (r3 + (1 - theta) r4)))
/// which holds Dormand-Prince's 4th-order continuous extension and, with r4 = 0, the cubic
/// Hermite interpolant of a fixed-step method. y(t0) = y0 and y(t0 + h) = y0 + r1 exactly.
template <int N>
struct DenseStep {
  double t0 = 0.0;  ///< s
  double h = 0.0;   ///< s
  StateVector<N> y0, r1, r2, r3, r4;

  [[nodiscard]] double t1() const noexcept { return t0 + h; }

  /// The state at t in [t0, t0 + h].
  [[nodiscard]] StateVector<N> operator()(double t) const noexcept {
    const double theta = h == 0.0 ? 1.0 : (t - t0) / h;
    const double theta1 = 1.0 - theta;
    return y0 + theta * (r1 + theta1 * (r2 + theta * (r3 + theta1 * r4)));
  }

  /// The first `M` components of the step, e.g. one subsystem of a coupled state.
  template <int M>
  [[nodiscard]] DenseStep<M> head() const noexcept {
    return {t0,
            h,
            y0.template head<M>(),
            r1.template head<M>(),
            r2.template head<M>(),
            r3.template head<M>(),
            r4.template head<M>()};
  }
};

/// The cubic Hermite interpolant of (t0, y0, f0) and (t0 + h, y1, f1), in DenseStep's form
/// (r4 = 0): the dense output of rk4 and rodas3, which know f at both ends of a step.
template <int N>
void hermite_dense_step(double t0, double h, const StateVector<N>& y0, const StateVector<N>& y1,
                        const StateVector<N>& f0, const StateVector<N>& f1, DenseStep<N>& dense) noexcept {
  dense.t0 = t0;
  dense.h = h;
  dense.y0 = y0;
  dense.r1 = y1 - y0;
  dense.r2 = h * f0 - dense.r1;
  dense.r3 = 2.0 * dense.r1 - h * f0 - h * f1;
  dense.r4.setZero();
}

/// Counters of one integration (SCENARIO.md, summary.json).
struct IntegratorStatistics {
  long accepted_steps = 0;        ///< `steps`
  long rejected_steps = 0;        ///< steps refused by error control
  long rhs_evaluations = 0;       ///< calls of the system's right-hand side
  long jacobian_evaluations = 0;  ///< calls of the system's linearization (implicit methods)

  IntegratorStatistics& operator+=(const IntegratorStatistics& other) noexcept {
    accepted_steps += other.accepted_steps;
    rejected_steps += other.rejected_steps;
    rhs_evaluations += other.rhs_evaluations;
    jacobian_evaluations += other.jacobian_evaluations;
    return *this;
  }
};

}  // namespace legsync
