#include "legsync/control/controller.hpp"

#include <cmath>
#include <sstream>

namespace legsync {
namespace {

void require(bool condition, const std::string& parameter, double value, const char* expected) {
  if (condition) return;
  std::ostringstream message;
  message.precision(17);
  message << "controller parameter " << parameter << " = " << value << ": expected " << expected;
  throw ControllerParameterError(parameter, message.str());
}

std::string indexed(const char* name, int index) {
  return std::string(name) + "[" + std::to_string(index) + "]";
}

bool all_finite(const Vector2& v) noexcept { return std::isfinite(v[0]) && std::isfinite(v[1]); }

}  // namespace

void validate_controller_parameters(const SlidingModeParameters& parameters) {
  const SlidingModeParameters& c = parameters;
  for (int n = 0; n < 2; ++n) {
    require(std::isfinite(c.lambda[n]) && c.lambda[n] > 0.0, indexed("lambda", n), c.lambda[n],
            "a finite number > 0 (1/s)");
  }
  require(std::isfinite(c.boundary_layer) && c.boundary_layer > 0.0, "boundary_layer", c.boundary_layer,
          "a finite number > 0 (rad/s)");
  const auto switching = static_cast<int>(c.switching);
  require(c.switching == Switching::sign || c.switching == Switching::saturation ||
              c.switching == Switching::tanh,
          "switching", switching, "sign, saturation or tanh");
  const auto gain = static_cast<int>(c.gain);
  require(c.gain == GainType::constant || c.gain == GainType::regressor, "gain", gain,
          "constant or regressor");
  if (c.gain == GainType::constant) {
    for (int n = 0; n < 2; ++n) {
      require(std::isfinite(c.k[n]) && c.k[n] > 0.0, indexed("k", n), c.k[n], "a finite gain > 0 (N m)");
    }
  } else {
    for (int j = 0; j < 4; ++j) {
      require(std::isfinite(c.pbar[j]) && c.pbar[j] >= 0.0, indexed("pbar", j), c.pbar[j],
              "a finite bound >= 0 (kg m^2)");
    }
    require(std::isfinite(c.xi) && c.xi >= 0.0, "xi", c.xi, "a finite margin >= 0 (N m)");
  }
}

std::string_view to_string(ControllerStatus status) noexcept {
  switch (status) {
    case ControllerStatus::ok:
      return "ok";
    case ControllerStatus::saturated:
      return "saturated";
    case ControllerStatus::non_finite_input:
      return "non_finite_input";
    case ControllerStatus::non_finite_output:
      return "non_finite_output";
  }
  return "?";
}

SlidingModeController::SlidingModeController(const LegSetup& setup)
    : SlidingModeController(setup.leg, setup.controller) {}

SlidingModeController::SlidingModeController(const LegModel& leg, const SlidingModeParameters& parameters)
    : leg_(leg), parameters_(parameters) {
  validate_controller_parameters(parameters_);
}

ControllerOutput SlidingModeController::update(const MeasuredJointState& state,
                                               const JointReference& reference) const noexcept {
  ControllerOutput out;
  if (!all_finite(state.q) || !all_finite(state.dq) || !all_finite(reference.q) ||
      !all_finite(reference.dq) || !all_finite(reference.ddq)) {
    out.status = ControllerStatus::non_finite_input;
    return out;
  }
  // MODEL.md, "Sliding-mode control": e, sigma, k_n and tau_n = k_n s(sigma_n). Only the
  // regressor gain needs the sines and cosines of q: a constant gain skips them.
  const JointTrig trig = parameters_.gain == GainType::regressor ? JointTrig(state.q) : JointTrig();
  const SlidingModeOutput law = sliding_mode_control(parameters_, leg_, trig, state.q, state.dq, reference);
  if (!all_finite(law.tau) || !all_finite(law.sigma) || !all_finite(law.gain)) {
    out.status = ControllerStatus::non_finite_output;
    return out;
  }
  out.torque = law.tau;
  out.details = law;
  const double layer = parameters_.boundary_layer;
  out.status = (std::abs(law.sigma[0]) >= layer || std::abs(law.sigma[1]) >= layer)
                   ? ControllerStatus::saturated
                   : ControllerStatus::ok;
  return out;
}

}  // namespace legsync
