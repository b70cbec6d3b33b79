// A reference for a leg's joints: position, velocity and acceleration at one instant.
#pragma once

#include "legsync/model/dynamics.hpp"

namespace legsync {

/// q_ref, dq_ref, ddq_ref of MODEL.md's sliding-mode law.
struct JointReference {
  Vector2 q = Vector2::Zero();    ///< rad
  Vector2 dq = Vector2::Zero();   ///< rad/s
  Vector2 ddq = Vector2::Zero();  ///< rad/s^2
};

/// A desired foot path point and the joint reference it maps to.
struct DesiredState {
  Vector2 foot = Vector2::Zero();  ///< x_d, m
  JointReference joints;           ///< q_d, dq_d, ddq_d
};

}  // namespace legsync
