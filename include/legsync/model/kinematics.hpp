// Forward and inverse kinematics, the Jacobian and its time derivative (MODEL.md,
// "Kinematics", erratum 1).
#pragma once

#include <cmath>
#include <numbers>

#include "legsync/model/dynamics.hpp"

namespace legsync {

/// Foot position (x, y) of joint angles q, m.
[[nodiscard]] inline Vector2 forward_kinematics(const LegModel& model, const JointTrig& trig) noexcept {
  return {model.l1() * trig.c1 + model.l2() * trig.c12, model.l1() * trig.s1 + model.l2() * trig.s12};
}
[[nodiscard]] inline Vector2 forward_kinematics(const LegModel& model, const Vector2& q) noexcept {
  return forward_kinematics(model, JointTrig(q));
}

/// J = d(x, y)/dq, m/rad.
[[nodiscard]] inline Matrix2 jacobian(const LegModel& model, const JointTrig& trig) noexcept {
  const double l1 = model.l1();
  const double l2 = model.l2();
  Matrix2 J;
  J << -l1 * trig.s1 - l2 * trig.s12, -l2 * trig.s12, l1 * trig.c1 + l2 * trig.c12, l2 * trig.c12;
  return J;
}

/// dJ/dt along the joint velocity dq, m/(rad s).
[[nodiscard]] inline Matrix2 jacobian_derivative(const LegModel& model, const JointTrig& trig,
                                                 const Vector2& dq) noexcept {
  const double l1 = model.l1();
  const double l2 = model.l2();
  const double w1 = dq[0];
  const double w12 = dq[0] + dq[1];
  Matrix2 dJ;
  dJ << -l1 * trig.c1 * w1 - l2 * trig.c12 * w12, -l2 * trig.c12 * w12,
      -l1 * trig.s1 * w1 - l2 * trig.s12 * w12, -l2 * trig.s12 * w12;
  return dJ;
}

/// Why inverse kinematics refused a point.
enum class InverseKinematicsStatus {
  ok,
  unreachable,  ///< |D| > 1: farther than l1 + l2 or nearer than |l1 - l2|
  singular,     ///< |sin q2| below the threshold: straight or folded knee, det J = 0
};

struct InverseKinematicsResult {
  InverseKinematicsStatus status = InverseKinematicsStatus::ok;
  Vector2 q = Vector2::Zero();  ///< rad, valid when status is ok
  double D = 0.0;               ///< cos q2 of the target (MODEL.md), for messages
};

/// Default singularity threshold on |sin q2| = |det J| / (l1 l2).
inline constexpr double kDefaultSingularityThreshold = 1e-3;

/// Inverse kinematics on knee branch `knee` (+1 or -1) (MODEL.md, erratum 1). q1 is in
/// (-pi, pi]; callers following a path unwrap it.
[[nodiscard]] inline InverseKinematicsResult inverse_kinematics(
    const LegModel& model, const Vector2& foot, int knee,
    double singularity_threshold = kDefaultSingularityThreshold) noexcept {
  const double l1 = model.l1();
  const double l2 = model.l2();
  InverseKinematicsResult result;
  result.D = (foot.squaredNorm() - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (!(std::abs(result.D) <= 1.0)) {
    result.status = InverseKinematicsStatus::unreachable;
    return result;
  }
  const double sin_q2 = (knee >= 0 ? 1.0 : -1.0) * std::sqrt(1.0 - result.D * result.D);
  if (std::abs(sin_q2) < singularity_threshold) {
    result.status = InverseKinematicsStatus::singular;
    return result;
  }
  const double q2 = std::atan2(sin_q2, result.D);
  const double q1 = std::atan2(foot[1], foot[0]) - std::atan2(l2 * sin_q2, l1 + l2 * result.D);
  result.q = {std::remainder(q1, 2.0 * std::numbers::pi), q2};
  return result;
}

}  // namespace legsync
