#include "legsync/sim/closed_loop.hpp"

#include <algorithm>

#include "legsync/model/joint_trig.hpp"
#include "legsync/model/kinematics.hpp"

namespace legsync {

MasterState MasterHistory::at(double t) const noexcept {
  if (steps_.empty()) return MasterState::Zero();
  // Queries mostly move forward a little: walk from the last hit, else bisect.
  std::size_t i = std::min(cursor_, steps_.size() - 1);
  if (t >= steps_[i].t0 && (t <= steps_[i].t1() || i + 1 == steps_.size())) {
    // hit
  } else if (i + 1 < steps_.size() && t >= steps_[i + 1].t0 && t <= steps_[i + 1].t1()) {
    ++i;
  } else {
    const auto after = std::upper_bound(steps_.begin(), steps_.end(), t,
                                        [](double time, const DenseStep<4>& s) { return time < s.t0; });
    i = after == steps_.begin() ? 0 : static_cast<std::size_t>(after - steps_.begin()) - 1;
  }
  cursor_ = i;
  const DenseStep<4>& step = steps_[i];
  return step(std::clamp(t, step.t0, step.t1()));
}

double MasterHistory::step_size_at(double t) const noexcept {
  if (steps_.empty()) return 0.0;
  const auto after = std::upper_bound(steps_.begin(), steps_.end(), t,
                                      [](double time, const DenseStep<4>& s) { return time < s.t0; });
  return (after == steps_.begin() ? steps_.front() : *(after - 1)).h;
}

void MasterHistory::discard_before(double t) {
  const auto first_kept =
      std::find_if(steps_.begin(), steps_.end(), [t](const DenseStep<4>& step) { return step.t1() >= t; });
  steps_.erase(steps_.begin(), first_kept);
  cursor_ = 0;
}

ClosedLoopState initial_state(const Scenario& scenario, const MasterTrajectory& trajectory) noexcept {
  ClosedLoopState x;
  x << scenario.master.initial_q, scenario.master.initial_dq, scenario.slave.initial_q,
      scenario.slave.initial_dq;
  if (scenario.master_mode == MasterMode::driven) {
    const DesiredState start = trajectory.evaluate(0.0);
    x.head<2>() = start.joints.q;
    x.segment<2>(2) = start.joints.dq;
  }
  return x;
}

ClosedLoop::ClosedLoop(const Scenario& scenario, const MasterTrajectory& trajectory,
                       const MasterHistory* history)
    : trajectory_(trajectory),
      driven_(scenario.master_mode == MasterMode::driven),
      master_leg_(scenario.master.leg),
      slave_leg_(scenario.slave.leg),
      master_control_(scenario.master.controller),
      slave_control_(scenario.slave.controller),
      mode_(scenario.sync.mode),
      delay_(scenario.delay()),
      master_initial_q_(initial_state(scenario, trajectory).head<2>()),
      history_(history) {}

const DesiredState& ClosedLoop::desired_at(double t) const noexcept {
  for (const DesiredCache& entry : desired_cache_) {
    if (entry.valid && entry.t == t) return entry.desired;
  }
  DesiredCache& entry = desired_cache_[desired_cache_next_];
  desired_cache_next_ = (desired_cache_next_ + 1) % kDesiredCacheSize;
  entry.desired = trajectory_.evaluate(t);
  entry.t = t;
  entry.valid = true;
  return entry.desired;
}

void ClosedLoop::master_dynamics(double t, const MasterState& xm, const JointTrig& trig,
                                 DesiredState& desired, SlidingModeOutput& control, Vector2& acceleration,
                                 bool need_acceleration) const noexcept {
  desired = desired_at(t);
  if (driven_) {
    // The record played back: the torque the natural leg's muscles must supply for it.
    const JointReference& d = desired.joints;
    control = SlidingModeOutput{};
    control.tau = inertia(master_leg_, trig) * d.ddq + coriolis(master_leg_, trig, d.dq) * d.dq +
                  gravity(master_leg_, trig);
    acceleration = d.ddq;
    return;
  }
  const Vector2 q = xm.head<2>();
  const Vector2 dq = xm.tail<2>();
  control = sliding_mode_control(master_control_, master_leg_, trig, q, dq, desired.joints);
  acceleration = need_acceleration ? forward_dynamics(master_leg_, trig, dq, control.tau) : Vector2::Zero();
}

Vector2 ClosedLoop::master_joints(double t, const MasterState& xm) const noexcept {
  return driven_ ? desired_at(t).joints.q : Vector2(xm.head<2>());
}

MasterState ClosedLoop::master_state(double t, const MasterState& xm,
                                     const DesiredState& desired) const noexcept {
  (void)t;
  if (!driven_) return xm;
  MasterState state;
  state << desired.joints.q, desired.joints.dq;
  return state;
}

JointReference ClosedLoop::delayed_master_reference(double t, bool need_acceleration) const noexcept {
  // SCENARIO.md: before the delay has passed, the master's initial posture at rest; then
  // the master's state at t - d, with ddq from the master's dynamics at t - d.
  JointReference reference;
  if (t < delay_ || history_ == nullptr || history_->empty()) {
    reference.q = master_initial_q_;
    return reference;
  }
  const double past = t - delay_;
  DesiredState desired;
  SlidingModeOutput control;
  const MasterState recorded = history_->at(past);
  const JointTrig trig = joint_trig(master_joints(past, recorded));
  master_dynamics(past, recorded, trig, desired, control, reference.ddq, need_acceleration);
  const MasterState xm = master_state(past, recorded, desired);
  reference.q = xm.head<2>();
  reference.dq = xm.tail<2>();
  return reference;
}

ClosedLoopEvaluation ClosedLoop::evaluate(double t, const ClosedLoopState& x) const noexcept {
  return evaluate(t, x, /*accelerations=*/true);
}

ClosedLoopEvaluation ClosedLoop::evaluate(double t, const ClosedLoopState& x,
                                          bool accelerations) const noexcept {
  ClosedLoopEvaluation e;
  // Both legs' trigonometry in one call (joint_trig.hpp): the master's joints are x's, or the
  // record's for a driven master.
  const Vector2 qs = x.segment<2>(4);
  const Vector2 dqs = x.segment<2>(6);
  joint_trig_pair(master_joints(t, x.head<4>()), qs, e.master_trig, e.slave_trig);
  master_dynamics(t, x.head<4>(), e.master_trig, e.desired, e.master, e.master_acceleration, accelerations);
  e.master_state = master_state(t, x.head<4>(), e.desired);
  if (mode_ == SyncMode::phase) {
    e.slave_reference.q = e.master_state.head<2>();
    e.slave_reference.dq = e.master_state.tail<2>();
    e.slave_reference.ddq = e.master_acceleration;
  } else {
    e.slave_reference = delayed_master_reference(t, accelerations);
  }
  if (slave_held_) {
    e.slave = SlidingModeOutput{};
    e.slave.tau = held_slave_torque_;
    e.slave.error = e.slave_reference.q - qs;
  } else {
    e.slave = sliding_mode_control(slave_control_, slave_leg_, e.slave_trig, qs, dqs, e.slave_reference);
  }
  e.slave_acceleration =
      accelerations ? forward_dynamics(slave_leg_, e.slave_trig, dqs, e.slave.tau) : Vector2::Zero();
  return e;
}

ClosedLoopState ClosedLoop::derivative(const ClosedLoopEvaluation& e, const ClosedLoopState& x) noexcept {
  ClosedLoopState dxdt;
  dxdt << e.master_state.tail<2>(), e.master_acceleration, x.segment<2>(6), e.slave_acceleration;
  return dxdt;
}

void ClosedLoop::operator()(double t, const ClosedLoopState& x, ClosedLoopState& dxdt) noexcept {
  dxdt = derivative(evaluate(t, x), x);
}

OutputRow ClosedLoop::observe(double t, const ClosedLoopState& x) {
  if (!driven_ && mode_ == SyncMode::phase && !slave_held_ && !track_bounds_ &&
      master_control_.gain == GainType::constant && slave_control_.gain == GainType::constant) {
    // The paper's configuration, the rows of every sweep: the same laws as evaluate() (the
    // test ClosedLoop.RowsAreTheEvaluationsColumns holds them equal), without what a row does
    // not hold (accelerations, the slave reference's ddq) or copy (the evaluation's record).
    const DesiredState& desired = desired_at(t);
    const Vector2 qm = x.head<2>(), dqm = x.segment<2>(2), qs = x.segment<2>(4), dqs = x.segment<2>(6);
    JointTrig master_trig, slave_trig;
    joint_trig_pair(qm, qs, master_trig, slave_trig);
    JointReference slave_reference;
    slave_reference.q = qm;
    slave_reference.dq = dqm;
    const SlidingModeOutput master =
        sliding_mode_control(master_control_, master_leg_, master_trig, qm, dqm, desired.joints);
    const SlidingModeOutput slave =
        sliding_mode_control(slave_control_, slave_leg_, slave_trig, qs, dqs, slave_reference);
    OutputRow row;
    row.t = t;
    row.qd = desired.joints.q;
    row.qm = qm;
    row.dqm = dqm;
    row.qs = qs;
    row.dqs = dqs;
    row.tau_m = master.tau;
    row.tau_s = slave.tau;
    row.em = master.error;
    row.es = slave.error;
    row.foot_d = desired.foot;
    row.foot_m = forward_kinematics(master_leg_, master_trig);
    row.foot_s = forward_kinematics(slave_leg_, slave_trig);
    row.qrs = qm;
    return row;
  }
  // A row holds no acceleration: they are needed only by a regressor gain's slave reference
  // (ddq_ref) and the regressor bounds (ddq_r).
  const ClosedLoopEvaluation e = evaluate(t, x, track_bounds_ || slave_control_.gain == GainType::regressor);
  OutputRow row;
  row.t = t;
  row.qd = e.desired.joints.q;
  row.qm = e.master_state.head<2>();
  row.dqm = e.master_state.tail<2>();
  row.qs = x.segment<2>(4);
  row.dqs = x.segment<2>(6);
  row.tau_m = e.master.tau;
  row.tau_s = e.slave.tau;
  row.em = e.desired.joints.q - row.qm;
  row.es = e.slave.error;
  row.foot_d = e.desired.foot;
  row.foot_m = forward_kinematics(master_leg_, e.master_trig);
  row.foot_s = forward_kinematics(slave_leg_, e.slave_trig);
  row.qrs = e.slave_reference.q;

  // Regressor bounds along the run, for eq. 28 gains "along a run" (legsync check).
  const auto include = [](RegressorBound& bound, const LegModel& leg, const SlidingModeParameters& c,
                          const JointTrig& trig, const Vector2& q, const Vector2& dq,
                          const JointReference& ref) {
    const Vector2 error = ref.q - q;
    const Vector2 dq_r = ref.dq + c.lambda.cwiseProduct(error);
    const Vector2 ddq_r = ref.ddq + c.lambda.cwiseProduct(ref.dq - dq);
    bound.include(regressor(leg, trig, dq, dq_r, ddq_r));
  };
  if (!track_bounds_) return row;
  if (!slave_held_) {
    include(slave_bound_, slave_leg_, slave_control_, e.slave_trig, row.qs, row.dqs, e.slave_reference);
  }
  if (!driven_) {
    include(master_bound_, master_leg_, master_control_, e.master_trig, row.qm, row.dqm, e.desired.joints);
  }
  return row;
}

}  // namespace legsync
