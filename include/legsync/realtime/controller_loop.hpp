// The core of a controller-in-the-loop run (`legsync loop`): both legs' SlidingModeController
// sampled at a fixed rate against the simulated plant, the torques held between samples
// (zero-order hold), as MODEL.md's legs and SCENARIO.md's phase and anti-phase rules say.
//
// Tick k at t = k T (T = 1 / rate): control(k) measures the plant, updates both controllers
// (the master follows the desired path; the slave the master, now in phase, one delay ago in
// anti-phase) and logs row k; step(k) integrates the plant over [k T, (k + 1) T] under the
// held torques with RK4 substeps that end on the next sample. Every buffer is sized by the
// constructor: control() and step() never allocate, throw or lock (tests/realtime proves it
// with an allocation counter), so they may run in a real-time thread. The timing (deadlines,
// sleeping, scheduling) is the caller's: apps/legsync/loop_command.cpp.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "legsync/control/controller.hpp"
#include "legsync/scenario/scenario.hpp"
#include "legsync/sim/closed_loop.hpp"
#include "legsync/sim/dense_step.hpp"
#include "legsync/sim/output_row.hpp"
#include "legsync/trajectory/master_trajectory.hpp"

namespace legsync {

/// Both legs' dynamics under torques held constant over a control period: x' = f(x), with
/// x = [q_m, dq_m, q_s, dq_s] (ClosedLoopState) and ddq = H^-1 (tau - C dq - g) per leg.
struct HeldTorquePlant {
  LegModel master;
  LegModel slave;
  Vector2 tau_m = Vector2::Zero();  ///< the master's held torques, N m
  Vector2 tau_s = Vector2::Zero();  ///< the slave's held torques, N m

  void operator()(double /*t*/, const ClosedLoopState& x, ClosedLoopState& dxdt) const noexcept {
    const Vector2 dqm = x.segment<2>(2);
    const Vector2 dqs = x.segment<2>(6);
    dxdt << dqm, forward_dynamics(master, Vector2(x.segment<2>(0)), dqm, tau_m), dqs,
        forward_dynamics(slave, Vector2(x.segment<2>(4)), dqs, tau_s);
  }
};

/// Both controllers at a fixed rate against the held-torque plant, with a pre-sized log.
class ControllerLoop {
 public:
  /// For `ticks` control periods of 1 / `rate` s (rate in Hz), the plant stepped by `substeps`
  /// RK4 steps per period. `trajectory` (the scenario's checked path) must outlive the loop.
  /// Validates both legs' controllers (ControllerParameterError) and the sizes
  /// (std::invalid_argument: rate > 0 and finite, ticks >= 1, substeps >= 1); sizes the log
  /// for rows 0..ticks.
  ControllerLoop(const Scenario& scenario, const MasterTrajectory& trajectory, double rate, long ticks,
                 int substeps);

  /// Tick k at t = k T, 0 <= k <= ticks(): measures, updates both controllers, logs row k and
  /// holds the torques for step(k). Returns false (and does nothing) for k out of range.
  bool control(long k) noexcept;
  /// The plant from t = k T to (k + 1) T under the held torques, 0 <= k < ticks(). Returns
  /// false (and does nothing) for k out of range.
  bool step(long k) noexcept;
  /// One control and plant step on a copy of the state, so the code and the data the loop
  /// touches are in cache and mapped before it starts; the loop's state is unchanged.
  void warm_up() noexcept;

  [[nodiscard]] bool state_finite() const noexcept { return x_.allFinite(); }
  /// The plant's state now: [q_m, dq_m, q_s, dq_s], rad and rad/s.
  [[nodiscard]] const ClosedLoopState& state() const noexcept { return x_; }
  /// One row per tick, timeseries.csv's (rows not yet logged hold zeros).
  [[nodiscard]] std::span<const OutputRow> rows() const noexcept { return rows_; }
  /// Per tick: the master's and the slave's controller status.
  [[nodiscard]] const std::vector<std::array<ControllerStatus, 2>>& statuses() const noexcept {
    return statuses_;
  }
  /// The plant's RK4 steps and right-hand-side evaluations so far.
  [[nodiscard]] const IntegratorStatistics& statistics() const noexcept { return statistics_; }
  [[nodiscard]] long ticks() const noexcept { return ticks_; }
  [[nodiscard]] double period() const noexcept { return period_; }  ///< s
  [[nodiscard]] int substeps() const noexcept { return substeps_; }

 private:
  /// The master's logged state one delay ago, linearly interpolated between ticks; before
  /// the delay has passed, its initial posture at rest (SCENARIO.md).
  [[nodiscard]] JointReference delayed_master(double t, std::size_t now) const noexcept;

  const MasterTrajectory& trajectory_;
  SlidingModeController master_, slave_;
  HeldTorquePlant plant_;
  double rate_, period_;
  long ticks_;
  int substeps_;
  double delay_;
  bool anti_phase_;
  ClosedLoopState x_, k1_, x1_;
  IntegratorStatistics statistics_;
  std::vector<OutputRow> rows_;
  std::vector<JointReference> master_record_;
  std::vector<std::array<ControllerStatus, 2>> statuses_;
};

}  // namespace legsync
