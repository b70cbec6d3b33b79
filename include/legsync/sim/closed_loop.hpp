// The master-slave closed loop as a system x' = f(t, x) (the Odeint "system" half), with
// SCENARIO.md's rules for the slave's reference in phase and in anti-phase.
#pragma once

#include <vector>

#include "legsync/control/gain_design.hpp"
#include "legsync/control/sliding_mode.hpp"
#include "legsync/scenario/scenario.hpp"
#include "legsync/sim/dense_step.hpp"
#include "legsync/sim/output_row.hpp"
#include "legsync/trajectory/master_trajectory.hpp"

namespace legsync {

/// x = [q_m1, q_m2, dq_m1, dq_m2, q_s1, q_s2, dq_s1, dq_s2].
using ClosedLoopState = StateVector<8>;
/// d f / d x of the closed loop, 8 x 8.
using ClosedLoopJacobian = Eigen::Matrix<double, 8, 8>;
/// The master's part of x: [q_m, dq_m].
using MasterState = StateVector<4>;

/// The master's past, from the dense output of accepted steps, for the delayed reference.
class MasterHistory {
 public:
  void append(const DenseStep<8>& step) { steps_.push_back(step.head<4>()); }
  /// x_m(t) for t within the recorded steps (clamped to them).
  [[nodiscard]] MasterState at(double t) const noexcept;
  [[nodiscard]] bool empty() const noexcept { return steps_.empty(); }
  [[nodiscard]] std::size_t size() const noexcept { return steps_.size(); }
  /// The size (s) of the recorded step that holds t (clamped to the recorded steps); 0 when empty.
  [[nodiscard]] double step_size_at(double t) const noexcept;
  /// Drops the steps that end before `t`: the delayed reference never looks further back
  /// than one delay, so a long run keeps about two delays of history, not the whole run.
  void discard_before(double t);

 private:
  std::vector<DenseStep<4>> steps_;
  mutable std::size_t cursor_ = 0;  // the last step found: queries move forward in time
};

/// Everything the closed loop computes at one instant.
struct ClosedLoopEvaluation {
  DesiredState desired;  ///< the master's desired path point
  /// The master's state used: x's master part, or the record itself for a `driven` master.
  MasterState master_state = MasterState::Zero();
  SlidingModeOutput master;  ///< master control law (driven: tau = the inverse dynamics along the record)
  SlidingModeOutput slave;   ///< slave control law
  JointReference slave_reference;
  Vector2 master_acceleration;  ///< ddq_m, rad/s^2
  Vector2 slave_acceleration;   ///< ddq_s, rad/s^2
  JointTrig master_trig;        ///< of q_m, computed once and shared
  JointTrig slave_trig;         ///< of q_s
};

/// x(0): the scenario's initial states; a driven master starts on its record, (q_d(0), dq_d(0)).
[[nodiscard]] ClosedLoopState initial_state(const Scenario& scenario,
                                            const MasterTrajectory& trajectory) noexcept;

class ClosedLoop {
 public:
  /// `history` must outlive the loop and hold the master's past by the time it is needed
  /// (anti-phase only: t - delay must lie inside it); it may be null in phase.
  /// A `driven` master (Scenario::master_mode) is the trajectory itself: its part of x
  /// follows dq_d, ddq_d, and the state used everywhere is the record's (q_d, dq_d).
  ClosedLoop(const Scenario& scenario, const MasterTrajectory& trajectory, const MasterHistory* history);

  /// dx/dt.
  void operator()(double t, const ClosedLoopState& x, ClosedLoopState& dxdt) noexcept;
  /// dx/dt from evaluate(t, x).
  [[nodiscard]] static ClosedLoopState derivative(const ClosedLoopEvaluation& e,
                                                  const ClosedLoopState& x) noexcept;

  /// The analytic Jacobian J = d(dx/dt)/dx at (t, x) (for implicit and Rosenbrock methods
  /// and the stiffness diagnosis). Where the switching function has a kink (|sigma| =
  /// boundary layer, or sigma = 0 under `sign`) it takes the one-sided derivative of the
  /// side sigma is on. In anti-phase the delayed reference does not depend on x.
  void jacobian(double t, const ClosedLoopState& x, ClosedLoopJacobian& J) const noexcept;

  /// The Jacobian and the explicit time derivative d(dx/dt)/dt at fixed x (the desired
  /// path, and in anti-phase the delayed reference, move with t), as Rosenbrock methods
  /// need them. A `regressor` gain's own dependence on x and t is differenced numerically
  /// (central differences); everything else is analytic.
  void linearize(double t, const ClosedLoopState& x, ClosedLoopJacobian& J,
                 ClosedLoopState& time_derivative) const noexcept;
  /// The same from `e` = evaluate(t, x), already made (a Rosenbrock step's start is the
  /// point of the last right-hand side), so nothing is evaluated twice.
  void linearize(double t, const ClosedLoopState& x, const ClosedLoopEvaluation& e, ClosedLoopJacobian& J,
                 ClosedLoopState& time_derivative) const noexcept;

  /// The Jacobian split as J = passive + feedback: `feedback` is H^-1 d tau/dx (the torques'
  /// dependence on the state, what a sampled controller holds between samples), `passive`
  /// the rest (the legs' own dynamics with the torques held).
  void linearize_split(double t, const ClosedLoopState& x, ClosedLoopJacobian& passive,
                       ClosedLoopJacobian& feedback, ClosedLoopState& time_derivative) const noexcept;
  /// The same from `e` = evaluate(t, x).
  void linearize_split(double t, const ClosedLoopState& x, const ClosedLoopEvaluation& e,
                       ClosedLoopJacobian& passive, ClosedLoopJacobian& feedback,
                       ClosedLoopState& time_derivative) const noexcept;

  [[nodiscard]] ClosedLoopEvaluation evaluate(double t, const ClosedLoopState& x) const noexcept;

  /// A sampled slave controller: from now on the slave's torque is `torque` (N m), held
  /// (zero-order hold) until the next call, and the slave's law is not evaluated; its
  /// reference and error in evaluate() are then the loop's own (phase rules) and the caller
  /// keeps the sampled controller's. The Jacobian has no slave feedback under a hold.
  void hold_slave_torque(const Vector2& torque) noexcept {
    slave_held_ = true;
    held_slave_torque_ = torque;
  }
  /// The output row at (t, x); widens the regressor bounds along the run (unless
  /// track_regressor_bounds(false)).
  [[nodiscard]] OutputRow observe(double t, const ClosedLoopState& x);
  /// Whether observe() widens the regressor bounds (default true). They cost a regressor per
  /// leg and row, and only eq. 28's gains along a run use them.
  void track_regressor_bounds(bool track) noexcept { track_bounds_ = track; }

  [[nodiscard]] const RegressorBound& master_regressor_bound() const noexcept { return master_bound_; }
  [[nodiscard]] const RegressorBound& slave_regressor_bound() const noexcept { return slave_bound_; }
  [[nodiscard]] double delay() const noexcept { return delay_; }

 private:
  /// The master's control and acceleration at (t, x_m) (zero unless need_acceleration), with
  /// `trig` of master_joints(t, x_m).
  void master_dynamics(double t, const MasterState& xm, const JointTrig& trig, DesiredState& desired,
                       SlidingModeOutput& control, Vector2& acceleration,
                       bool need_acceleration = true) const noexcept;
  /// The master's joint angles at t: x_m's, or the record's for a driven master.
  [[nodiscard]] Vector2 master_joints(double t, const MasterState& xm) const noexcept;
  [[nodiscard]] JointReference delayed_master_reference(double t, bool need_acceleration) const noexcept;
  /// evaluate(); without `accelerations`, both legs' accelerations and the slave reference's
  /// ddq are left zero (an output row holds none).
  [[nodiscard]] ClosedLoopEvaluation evaluate(double t, const ClosedLoopState& x,
                                              bool accelerations) const noexcept;
  /// xm, or the record's (q_d, dq_d) for a driven master.
  [[nodiscard]] MasterState master_state(double t, const MasterState& xm,
                                         const DesiredState& desired) const noexcept;

  const MasterTrajectory& trajectory_;
  bool driven_;
  LegModel master_leg_, slave_leg_;
  SlidingModeParameters master_control_, slave_control_;
  SyncMode mode_;
  double delay_;
  Vector2 master_initial_q_;
  const MasterHistory* history_;
  RegressorBound master_bound_, slave_bound_;
  bool track_bounds_ = true;
  // The desired path at the last four times asked (a recorded path's spline, or a circle
  // off its table, costs a good part of a right-hand side; stages of a step share times: RODAS's last two,
  // Dormand-Prince's FSAL stage, a step's start and the last stage of the step before, Newton iterations).
  // Four entries, so that the output rows' times between steps, and in anti-phase the delayed reference's t -
  // delay, do not push out the next step's start. Mutable state: a ClosedLoop is not shared between threads.
  struct DesiredCache {
    double t = 0.0;
    bool valid = false;
    DesiredState desired;
  };
  static constexpr int kDesiredCacheSize = 4;
  mutable DesiredCache desired_cache_[kDesiredCacheSize];
  mutable int desired_cache_next_ = 0;
  [[nodiscard]] const DesiredState& desired_at(double t) const noexcept;
  bool slave_held_ = false;
  Vector2 held_slave_torque_ = Vector2::Zero();
};

}  // namespace legsync
