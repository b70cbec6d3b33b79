// The sliding-mode controller as a component for a real control loop (MODEL.md,
// "Sliding-mode control"; paper section 5): constructed once, validating, from a scenario's
// leg and controller or from parameters; then `update(measured state, reference)` gives the
// torque. update() is noexcept and never allocates, throws or locks (a test counts operator
// new around ten thousand updates), so it may run in a hard or soft real-time loop.
//
// The Pinocchio/MuJoCo split: the controller holds only immutable parameters (the leg's
// LegModel and the SlidingModeParameters), validated in the constructor, where exceptions
// belong. The law has no internal state, so update() is const: one controller may serve any
// number of threads, and everything an update computes is returned in ControllerOutput (the
// "data" half).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "legsync/control/sliding_mode.hpp"
#include "legsync/model/leg_model.hpp"
#include "legsync/scenario/scenario.hpp"
#include "legsync/trajectory/joint_reference.hpp"

namespace legsync {

/// An invalid controller parameter; `parameter()` names it ("lambda[0]", "boundary_layer",
/// "k[1]", "pbar[2]", "xi", "switching", "gain").
class ControllerParameterError : public std::invalid_argument {
 public:
  ControllerParameterError(std::string parameter, const std::string& message)
      : std::invalid_argument(message), parameter_(std::move(parameter)) {}
  [[nodiscard]] const std::string& parameter() const noexcept { return parameter_; }

 private:
  std::string parameter_;
};

/// Throws ControllerParameterError at the first parameter of `parameters` that the law
/// cannot use (the same rules as a scenario's [master.controller] / [slave.controller]):
///  - lambda[n] finite and > 0, 1/s;
///  - boundary_layer finite and > 0, rad/s (also under `sign`, where it only sets the
///    `saturated` status);
///  - switching and gain one of their enumerators;
///  - constant gain: k[n] finite and > 0, N m;
///  - regressor gain: pbar[j] finite and >= 0, kg m^2, and xi finite and >= 0, N m.
void validate_controller_parameters(const SlidingModeParameters& parameters);

/// The leg's measured joint state at one sample instant.
struct MeasuredJointState {
  Vector2 q = Vector2::Zero();   ///< joint angles q1 (thigh from +x), q2 (knee), rad (MODEL.md, "Frames")
  Vector2 dq = Vector2::Zero();  ///< joint velocities, rad/s
};

/// What one update found, besides the torque. A small, trivially copyable code.
enum class ControllerStatus : std::uint8_t {
  ok = 0,                 ///< every |sigma_n| inside the boundary layer: the torque is k_n s(sigma_n)
  saturated = 1,          ///< some |sigma_n| >= boundary_layer (the reaching phase): under `saturation`
                          ///< that joint's torque is at its gain limit, |tau_n| = k_n; under `tanh`,
                          ///< |tau_n| >= tanh(1) k_n; under `sign` every torque is always +-k_n and
                          ///< the status still says whether sigma is outside the layer
  non_finite_input = 2,   ///< a NaN or infinity in the state or the reference: torque zero
  non_finite_output = 3,  ///< finite inputs, but the law overflowed (e.g. |dq| ~ 1e160 in the
                          ///< regressor gain): torque zero
};

[[nodiscard]] std::string_view to_string(ControllerStatus status) noexcept;

/// The result of one update.
struct ControllerOutput {
  /// The joint torques to apply, N m: tau_n = k_n s(sigma_n) (MODEL.md, erratum 5). Always
  /// finite: zero, the actuators limp, when status is non_finite_input or non_finite_output
  /// (the caller's safety layer decides what happens next).
  Vector2 torque = Vector2::Zero();
  ControllerStatus status = ControllerStatus::ok;
  /// Everything the law computed: tau (= torque), e = q_ref - q (rad), sigma = de + Lambda e
  /// (rad/s) and the gains k_n used (N m). All zero unless the status is ok or saturated.
  SlidingModeOutput details;
};

/// One leg's sliding-mode controller (MODEL.md, "Sliding-mode control"):
///   e = q_ref - q, sigma = de + Lambda e, tau_n = k_n s(sigma_n), n = 1, 2,
/// with s the `sign`, `saturation` sat(sigma/Delta) or `tanh`(sigma/Delta) switching and k
/// the `constant` gain or the on-line `regressor` gain of eq. 28,
///   k_n(t) = sum_j |Y_nj(t)| pbar_j + |w_n(t)| + xi.
/// update() gives exactly sliding_mode_control(parameters(), leg(), q, dq, reference), plus
/// the status and the non-finite guard.
class SlidingModeController {
 public:
  /// The controller of a scenario's leg: `setup.leg` and `setup.controller` (scenario.master
  /// or scenario.slave). Throws ControllerParameterError (a std::invalid_argument).
  explicit SlidingModeController(const LegSetup& setup);
  /// From a validated leg (LegModel::from_physical or from_base) and controller parameters.
  /// Throws ControllerParameterError (a std::invalid_argument).
  SlidingModeController(const LegModel& leg, const SlidingModeParameters& parameters);

  /// The torque for the leg measured at `state` following `reference` (q_ref in rad, dq_ref
  /// in rad/s, ddq_ref in rad/s^2; ddq_ref is used by the regressor gain only). Never
  /// allocates, throws or locks; its cost does not depend on the values (no loops, no
  /// iteration): one regressor evaluation with the regressor gain, none with a constant one.
  [[nodiscard]] ControllerOutput update(const MeasuredJointState& state,
                                        const JointReference& reference) const noexcept;

  /// The leg the regressor gain is evaluated on.
  [[nodiscard]] const LegModel& leg() const noexcept { return leg_; }
  /// Lambda, switching, Delta, gain type, k or pbar and xi.
  [[nodiscard]] const SlidingModeParameters& parameters() const noexcept { return parameters_; }

 private:
  LegModel leg_;
  SlidingModeParameters parameters_;
};

}  // namespace legsync
