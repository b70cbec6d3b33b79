// The mutable workspace of one leg (the Pinocchio/MuJoCo "data" half): everything an
// evaluation computes, sized at compile time, filled by free functions over an immutable
// LegModel. A controller or simulator keeps one LegData per leg and reuses it, so nothing is
// allocated or recomputed in its loop.
#pragma once

#include "legsync/model/dynamics.hpp"
#include "legsync/model/kinematics.hpp"

namespace legsync {

struct LegData {
  Vector2 q = Vector2::Zero();                             ///< joint angles of the last update, rad
  Vector2 dq = Vector2::Zero();                            ///< joint velocities of the last update, rad/s
  JointTrig trig;                                          ///< sines and cosines of q
  Matrix2 H = Matrix2::Identity();                         ///< inertia, kg m^2
  Matrix2 C = Matrix2::Zero();                             ///< Coriolis matrix, kg m^2/s
  Vector2 g = Vector2::Zero();                             ///< gravity torques, N m
  Regressor regressor{Matrix24::Zero(), Vector2::Zero()};  ///< Y, w of the last update_regressor
  Vector2 foot = Vector2::Zero();                          ///< foot position, m
  Matrix2 J = Matrix2::Zero();                             ///< Jacobian, m/rad
};

/// Fills q, dq, trig, H, C and g (MODEL.md, "Dynamics").
inline void update_dynamics(const LegModel& model, const Vector2& q, const Vector2& dq,
                            LegData& data) noexcept {
  data.q = q;
  data.dq = dq;
  data.trig = JointTrig(q);
  data.H = inertia(model, data.trig);
  data.C = coriolis(model, data.trig, dq);
  data.g = gravity(model, data.trig);
}

/// Fills the regressor at the state of the last update_dynamics (MODEL.md, "Regressor").
inline void update_regressor(const LegModel& model, const Vector2& dq_r, const Vector2& ddq_r,
                             LegData& data) noexcept {
  data.regressor = regressor(model, data.trig, data.dq, dq_r, ddq_r);
}

/// Fills foot and J at the state of the last update_dynamics (MODEL.md, "Kinematics").
inline void update_kinematics(const LegModel& model, LegData& data) noexcept {
  data.foot = forward_kinematics(model, data.trig);
  data.J = jacobian(model, data.trig);
}

/// ddq = H^-1 (tau - C dq - g) from the workspace of the last update_dynamics, rad/s^2.
[[nodiscard]] inline Vector2 acceleration(const LegData& data, const Vector2& tau) noexcept {
  return solve_inertia(data.H, tau - data.C * data.dq - data.g);
}

}  // namespace legsync
