// Rigid-body dynamics of the planar two-link leg, as free functions over an immutable
// LegModel (MODEL.md, "Dynamics" and "Regressor"). Everything here is fixed-size, inline,
// noexcept and allocation-free: it is the simulator's and the controller's hot path.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "legsync/model/leg_model.hpp"

namespace legsync {

using Vector2 = Eigen::Vector2d;
using Matrix2 = Eigen::Matrix2d;
using Vector4 = Eigen::Vector4d;
using Matrix24 = Eigen::Matrix<double, 2, 4>;

/// The sines and cosines of one joint configuration, computed once and shared by every
/// term that needs them (so a right-hand side evaluates each trigonometric function once).
struct JointTrig {
  /// sin q1, cos q1, sin q2, cos q2, sin(q1+q2), cos(q1+q2); q = 0 by default.
  double s1 = 0.0, c1 = 1.0, s2 = 0.0, c2 = 1.0, s12 = 0.0, c12 = 1.0;
  JointTrig() noexcept = default;
  explicit JointTrig(const Vector2& q) noexcept
      : s1(std::sin(q[0])),
        c1(std::cos(q[0])),
        s2(std::sin(q[1])),
        c2(std::cos(q[1])),
        s12(s1 * c2 + c1 * s2),
        c12(c1 * c2 - s1 * s2) {}
};

/// H(q), kg m^2 (MODEL.md: H11 = alpha + 2 eps c2 + 2 eta s2, H12 = beta + eps c2 + eta s2).
[[nodiscard]] inline Matrix2 inertia(const LegModel& model, const JointTrig& trig) noexcept {
  const BaseLegParameters& p = model.base();
  const double u = p.epsilon * trig.c2 + p.eta * trig.s2;
  Matrix2 H;
  H << p.alpha + 2.0 * u, p.beta + u, p.beta + u, p.beta;
  return H;
}

/// h = epsilon s2 - eta c2, the factor of every Coriolis term (MODEL.md).
[[nodiscard]] inline double coriolis_factor(const LegModel& model, const JointTrig& trig) noexcept {
  return model.base().epsilon * trig.s2 - model.base().eta * trig.c2;
}

/// C(q, dq) with dH/dt - 2C skew-symmetric (MODEL.md, erratum 2), kg m^2/s.
[[nodiscard]] inline Matrix2 coriolis(const LegModel& model, const JointTrig& trig,
                                      const Vector2& dq) noexcept {
  const double h = coriolis_factor(model, trig);
  Matrix2 C;
  C << -h * dq[1], -h * (dq[0] + dq[1]), h * dq[0], 0.0;
  return C;
}

/// g(q), the gradient of the potential energy, N m (MODEL.md, erratum 3).
[[nodiscard]] inline Vector2 gravity(const LegModel& model, const JointTrig& trig) noexcept {
  const BaseLegParameters& p = model.base();
  const double shank = p.rho2 * (p.epsilon * trig.c12 + p.eta * trig.s12);
  return {p.rho2 * model.gravity_moment() * trig.c1 + shank, shank};
}

/// tau = H ddq + C dq + g, N m.
[[nodiscard]] inline Vector2 inverse_dynamics(const LegModel& model, const Vector2& q, const Vector2& dq,
                                              const Vector2& ddq) noexcept {
  const JointTrig trig(q);
  return inertia(model, trig) * ddq + coriolis(model, trig, dq) * dq + gravity(model, trig);
}

/// H^-1 b for a 2x2 H, by Cramer's rule (H is positive definite: LegModel guarantees it).
[[nodiscard]] inline Vector2 solve_inertia(const Matrix2& H, const Vector2& b) noexcept {
  const double det = H(0, 0) * H(1, 1) - H(0, 1) * H(1, 0);
  return {(H(1, 1) * b[0] - H(0, 1) * b[1]) / det, (H(0, 0) * b[1] - H(1, 0) * b[0]) / det};
}

/// ddq = H^-1 (tau - C dq - g), rad/s^2.
[[nodiscard]] inline Vector2 forward_dynamics(const LegModel& model, const JointTrig& trig, const Vector2& dq,
                                              const Vector2& tau) noexcept {
  return solve_inertia(inertia(model, trig), tau - coriolis(model, trig, dq) * dq - gravity(model, trig));
}

[[nodiscard]] inline Vector2 forward_dynamics(const LegModel& model, const Vector2& q, const Vector2& dq,
                                              const Vector2& tau) noexcept {
  return forward_dynamics(model, JointTrig(q), dq, tau);
}

/// The regressor: H ddq_r + C dq_r + g = Y p + w (MODEL.md, "Regressor", erratum 4).
struct Regressor {
  Matrix24 Y;  ///< multiplies p = [alpha beta epsilon eta], rad/s^2
  Vector2 w;   ///< [rho1 rho2 c1, 0], N m
};

[[nodiscard]] inline Regressor regressor(const LegModel& model, const JointTrig& trig, const Vector2& dq,
                                         const Vector2& dq_r, const Vector2& ddq_r) noexcept {
  const BaseLegParameters& p = model.base();
  const double a1 = 2.0 * ddq_r[0] + ddq_r[1];
  const double v1 = dq[1] * dq_r[0] + (dq[0] + dq[1]) * dq_r[1];
  const double v2 = dq[0] * dq_r[0];
  Regressor r;
  r.Y << ddq_r[0] + p.rho2 * trig.c1, ddq_r[1] - p.rho2 * trig.c1,
      trig.c2 * a1 - trig.s2 * v1 + p.rho2 * trig.c12, trig.s2 * a1 + trig.c2 * v1 + p.rho2 * trig.s12, 0.0,
      ddq_r[0] + ddq_r[1], trig.c2 * ddq_r[0] + trig.s2 * v2 + p.rho2 * trig.c12,
      trig.s2 * ddq_r[0] - trig.c2 * v2 + p.rho2 * trig.s12;
  r.w << p.rho1 * p.rho2 * trig.c1, 0.0;
  return r;
}

/// Kinetic energy 1/2 dq^T H dq, J.
[[nodiscard]] inline double kinetic_energy(const LegModel& model, const Vector2& q,
                                           const Vector2& dq) noexcept {
  return 0.5 * dq.dot(inertia(model, JointTrig(q)) * dq);
}

/// Potential energy P(q) with grad P = g(q) and P = 0 at q = 0, J:
/// P = rho2 [(alpha - beta + rho1) s1 + epsilon s12 - eta c12] - rho2 (-eta).
[[nodiscard]] inline double potential_energy(const LegModel& model, const Vector2& q) noexcept {
  const BaseLegParameters& p = model.base();
  const JointTrig trig(q);
  return p.rho2 * (model.gravity_moment() * trig.s1 + p.epsilon * trig.s12 - p.eta * trig.c12 + p.eta);
}

/// Total mechanical energy, J.
[[nodiscard]] inline double mechanical_energy(const LegModel& model, const Vector2& q,
                                              const Vector2& dq) noexcept {
  return kinetic_energy(model, q, dq) + potential_energy(model, q);
}

}  // namespace legsync
