// What every external solver's run shares with legsync::simulate: the segments of the method
// of steps, the output rows from a dense output, and a step of a solver's dense output turned
// into the DenseStep that legsync::MasterHistory holds.
#pragma once

#include <Eigen/LU>
#include <cmath>
#include <vector>

#include "legsync/scenario/scenario.hpp"
#include "legsync/sim/closed_loop.hpp"
#include "legsync/sim/dense_step.hpp"
#include "legsync/sim/output_row.hpp"
#include "legsync/sim/simulate.hpp"

namespace legsync::bench {

/// The segment boundaries of simulate(): every multiple of the delay in anti-phase (so the
/// delayed reference's jump at t = delay, and its echoes, fall on step boundaries and the
/// master's past is recorded before it is needed), else [0, duration].
[[nodiscard]] inline std::vector<double> segment_boundaries(const Scenario& scenario) {
  const double duration = scenario.simulation.duration;
  const double delay = scenario.delay();
  std::vector<double> boundaries{0.0};
  if (scenario.sync.mode == SyncMode::anti_phase && delay > 0.0) {
    for (double b = delay; b < duration * (1.0 - 1e-12); b += delay) boundaries.push_back(b);
  }
  boundaries.push_back(duration);
  return boundaries;
}

/// The output rows at the scenario's output times, as simulate() makes them: for every
/// output time a step reaches, ClosedLoop::observe at the step's dense output.
class RowRecorder {
 public:
  RowRecorder(const Scenario& scenario, ClosedLoop& loop, OutputRows& rows)
      : times_(scenario.simulation.duration, scenario.simulation.output_dt), loop_(loop), rows_(rows) {
    rows_.reserve(times_.size());
    loop_.track_regressor_bounds(false);  // as the legsync methods' runs (MethodRun::rows)
  }

  /// The rows at the output times up to t1; state_at(t) is the dense output at t.
  template <class StateAt>
  void record_until(double t1, StateAt&& state_at) {
    while (next_ < times_.size() && times_[next_] <= t1) {
      const double t = times_[next_++];
      rows_.push_back(loop_.observe(t, state_at(t)));
    }
  }

  /// The rows left (rounding may leave the last output time a hair past the last step).
  void finish(const ClosedLoopState& x) {
    while (next_ < times_.size()) rows_.push_back(loop_.observe(times_[next_++], x));
  }

 private:
  OutputTimeGrid times_;
  std::size_t next_ = 0;
  ClosedLoop& loop_;
  OutputRows& rows_;
};

/// The quartic through a solver's dense output at t0 + theta h, theta = 0, 1/4, 1/2, 3/4, 1, in
/// DenseStep's (Hairer's) form. Neither solver's interpolant is a quartic in general: Odeint's
/// dopri5 calc_state is of degree 5 in theta (a Hermite form with a linear correction), CVODE's
/// of the method's current order (up to 5 for BDF, 12 for Adams), so this is their
/// interpolant at five points; see append_dense_output for how close it stays.
template <class StateAt>
[[nodiscard]] DenseStep<8> dense_step_through(double t0, double t1, StateAt&& state_at) {
  // p(theta) = y(theta) - y0 = a1 theta + a2 theta^2 + a3 theta^3 + a4 theta^4 at the nodes.
  static const Eigen::Matrix4d kInverseVandermonde = [] {
    Eigen::Matrix4d v;
    for (int k = 0; k < 4; ++k) {
      const double theta = 0.25 * (k + 1);
      for (int j = 0; j < 4; ++j) v(k, j) = std::pow(theta, j + 1);
    }
    return Eigen::Matrix4d(v.inverse());
  }();
  DenseStep<8> step;
  step.t0 = t0;
  step.h = t1 - t0;
  step.y0 = state_at(t0);
  Eigen::Matrix<double, 8, 4> p;
  for (int k = 0; k < 4; ++k) {
    p.col(k) = (k == 3 ? state_at(t1) : state_at(t0 + 0.25 * (k + 1) * step.h)) - step.y0;
  }
  const Eigen::Matrix<double, 8, 4> a = p * kInverseVandermonde.transpose();
  // theta (r1 + (1 - theta) (r2 + theta (r3 + (1 - theta) r4))) expanded:
  // a1 = r1 + r2, a2 = r3 + r4 - r2, a3 = -(r3 + 2 r4), a4 = r4.
  step.r4 = a.col(3);
  step.r3 = -a.col(2) - 2.0 * a.col(3);
  step.r2 = -a.col(1) - a.col(2) - a.col(3);
  step.r1 = a.col(0) + a.col(1) + a.col(2) + a.col(3);
  return step;
}

/// A solver's step [t0, t1] into the master's history, as two quartics (dense_step_through) on
/// its halves. Measured on the paper scenario with Odeint's dopri5, one quartic per step stays
/// within 5e-7 (rtol 1e-3) and 2e-10 (rtol 1e-8) of calc_state in the master's angles and
/// velocities; the two halves within 6e-9 and 2e-12, far inside the solver's own error, for
/// no right-hand-side evaluation.
template <class StateAt>
void append_dense_output(MasterHistory& history, double t0, double t1, StateAt&& state_at) {
  const double middle = t0 + 0.5 * (t1 - t0);
  history.append(dense_step_through(t0, middle, state_at));
  history.append(dense_step_through(middle, t1, state_at));
}

}  // namespace legsync::bench
