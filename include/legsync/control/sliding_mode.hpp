// Sliding-mode control of one leg (MODEL.md, "Sliding-mode control"; paper section 5).
// Parameters are immutable; the law is a noexcept, allocation-free free function.
#pragma once

#include <cmath>
#include <string_view>

#include "legsync/model/dynamics.hpp"
#include "legsync/trajectory/joint_reference.hpp"

namespace legsync {

/// s(sigma) of the law tau_n = k_n s(sigma_n).
enum class Switching {
  sign,        ///< the ideal law sgn(sigma); chatters
  saturation,  ///< sat(sigma / boundary_layer), the paper's choice
  tanh,        ///< tanh(sigma / boundary_layer), smooth
};

/// How k_n is obtained.
enum class GainType {
  regressor,  ///< k_n(t) = sum_j |Y_nj(t)| pbar_j + |w_n(t)| + xi, on line (MODEL.md)
  constant,   ///< the fixed k
};

[[nodiscard]] std::string_view to_string(Switching switching) noexcept;
[[nodiscard]] std::string_view to_string(GainType gain) noexcept;

/// Parameters of a sliding-mode controller.
struct SlidingModeParameters {
  Vector2 lambda = {5.0, 5.0};  ///< diagonal of Lambda, 1/s
  Switching switching = Switching::saturation;
  double boundary_layer = 0.05;  ///< Delta of sat(sigma/Delta) or tanh(sigma/Delta), rad/s
  GainType gain = GainType::constant;
  Vector2 k = {0.0, 0.0};          ///< constant gains, N m (gain = constant)
  Vector4 pbar = Vector4::Zero();  ///< bounds on |alpha|, |beta|, |epsilon|, |eta|, kg m^2
  double xi = 0.0;                 ///< the reaching margin of eq. 28, N m
};

/// Everything the law computed, for logging and metrics.
struct SlidingModeOutput {
  Vector2 tau = Vector2::Zero();    ///< joint torques, N m
  Vector2 error = Vector2::Zero();  ///< e = q_ref - q, rad
  Vector2 sigma = Vector2::Zero();  ///< de + Lambda e, rad/s
  Vector2 gain = Vector2::Zero();   ///< k_n used, N m
};

/// s(sigma) for one joint.
[[nodiscard]] inline double switching_function(Switching switching, double sigma,
                                               double boundary_layer) noexcept {
  switch (switching) {
    case Switching::sign:
      return sigma > 0.0 ? 1.0 : (sigma < 0.0 ? -1.0 : 0.0);
    case Switching::saturation:
      // The same values as clamping sigma / Delta to [-1, 1] (Delta > 0), but the branch does
      // not wait for the division, which is needed only inside the layer.
      if (sigma >= boundary_layer) return 1.0;
      if (sigma <= -boundary_layer) return -1.0;
      return sigma / boundary_layer;
    case Switching::tanh:
      return std::tanh(sigma / boundary_layer);
  }
  return 0.0;
}

/// The regressor gain k_n = sum_j |Y_nj| pbar_j + |w_n| + xi (MODEL.md, eq. 28 on line).
[[nodiscard]] inline Vector2 regressor_gain(const Regressor& r, const Vector4& pbar, double xi) noexcept {
  return (r.Y.cwiseAbs() * pbar + r.w.cwiseAbs()).array() + xi;
}

/// The sliding-mode law for a leg at (q, dq) following `reference`:
///   e = q_ref - q, dq_r = dq_ref + Lambda e, ddq_r = ddq_ref + Lambda de,
///   sigma = de + Lambda e, tau_n = k_n s(sigma_n)                (MODEL.md; erratum 5)
[[nodiscard]] inline SlidingModeOutput sliding_mode_control(const SlidingModeParameters& params,
                                                            const LegModel& leg, const JointTrig& trig,
                                                            const Vector2& q, const Vector2& dq,
                                                            const JointReference& reference) noexcept {
  SlidingModeOutput out;
  out.error = reference.q - q;
  const Vector2 de = reference.dq - dq;
  out.sigma = de + params.lambda.cwiseProduct(out.error);
  if (params.gain == GainType::constant) {
    out.gain = params.k;
  } else {
    const Vector2 dq_r = reference.dq + params.lambda.cwiseProduct(out.error);
    const Vector2 ddq_r = reference.ddq + params.lambda.cwiseProduct(de);
    out.gain = regressor_gain(regressor(leg, trig, dq, dq_r, ddq_r), params.pbar, params.xi);
  }
  // As one vector from registers: two scalar stores read back as one 128-bit load (the next
  // copy of tau) cannot be forwarded and stall, and this is in every right-hand side.
  const Vector2 switched(switching_function(params.switching, out.sigma[0], params.boundary_layer),
                         switching_function(params.switching, out.sigma[1], params.boundary_layer));
  out.tau = out.gain.cwiseProduct(switched);
  return out;
}

[[nodiscard]] inline SlidingModeOutput sliding_mode_control(const SlidingModeParameters& params,
                                                            const LegModel& leg, const Vector2& q,
                                                            const Vector2& dq,
                                                            const JointReference& reference) noexcept {
  return sliding_mode_control(params, leg, JointTrig(q), q, dq, reference);
}

}  // namespace legsync
