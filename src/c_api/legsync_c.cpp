// The C ABI of include/legsync/legsync_c.h over legsync::SlidingModeController. Every
// exception stops here: creation turns it into an error code and a message; update cannot
// throw (it is noexcept and allocation-free).
#include "legsync/legsync_c.h"

#include <cstring>
#include <exception>
#include <new>
#include <string>
#include <string_view>

#include "legsync/control/controller.hpp"
#include "legsync/io/scenario_reader.hpp"
#include "legsync/io/summary_json.hpp"

struct legsync_controller {
  legsync::SlidingModeController controller;
};

namespace {

/// Copies `message` into the caller's buffer, NUL-terminated, truncated to fit.
void report(char* error, size_t error_size, std::string_view message) noexcept {
  if (error == nullptr || error_size == 0) return;
  const size_t length = message.size() < error_size - 1 ? message.size() : error_size - 1;
  std::memcpy(error, message.data(), length);
  error[length] = '\0';
}

int fail(char* error, size_t error_size, int code, std::string_view what, std::string_view message) noexcept {
  try {
    report(error, error_size, std::string(what) + ": " + std::string(message));
  } catch (...) {
    report(error, error_size, message);
  }
  return code;
}

/// Runs `make` (which returns a new controller) and turns every exception into a code.
template <class Make>
int create(const char* what, legsync_controller** controller, char* error, size_t error_size,
           Make&& make) noexcept {
  if (controller == nullptr) {
    return fail(error, error_size, LEGSYNC_ERROR_NULL_ARGUMENT, what, "the controller pointer is NULL");
  }
  *controller = nullptr;
  try {
    *controller = make();
    report(error, error_size, "");
    return LEGSYNC_OK;
  } catch (const legsync::ScenarioError& e) {
    return fail(error, error_size, LEGSYNC_ERROR_SCENARIO, what, e.what());
  } catch (const std::invalid_argument& e) {
    return fail(error, error_size, LEGSYNC_ERROR_INVALID_ARGUMENT, what, e.what());
  } catch (const std::bad_alloc&) {
    return fail(error, error_size, LEGSYNC_ERROR_OUT_OF_MEMORY, what, "out of memory");
  } catch (const std::exception& e) {
    return fail(error, error_size, LEGSYNC_ERROR_INTERNAL, what, e.what());
  } catch (...) {
    return fail(error, error_size, LEGSYNC_ERROR_INTERNAL, what, "unknown error");
  }
}

// The C codes mapped one by one (the C++ enumerators are in another order); an unknown code
// is refused naming the parameter and the codes it may take.
legsync::Switching switching(int32_t code) {
  switch (code) {
    case LEGSYNC_SWITCHING_SIGN:
      return legsync::Switching::sign;
    case LEGSYNC_SWITCHING_SATURATION:
      return legsync::Switching::saturation;
    case LEGSYNC_SWITCHING_TANH:
      return legsync::Switching::tanh;
    default:
      throw legsync::ControllerParameterError(
          "switching", "controller parameter switching = " + std::to_string(code) +
                           ": expected LEGSYNC_SWITCHING_SIGN (0), LEGSYNC_SWITCHING_SATURATION (1) or "
                           "LEGSYNC_SWITCHING_TANH (2)");
  }
}

legsync::GainType gain_type(int32_t code) {
  switch (code) {
    case LEGSYNC_GAIN_CONSTANT:
      return legsync::GainType::constant;
    case LEGSYNC_GAIN_REGRESSOR:
      return legsync::GainType::regressor;
    default:
      throw legsync::ControllerParameterError(
          "gain", "controller parameter gain = " + std::to_string(code) +
                      ": expected LEGSYNC_GAIN_CONSTANT (0) or LEGSYNC_GAIN_REGRESSOR (1)");
  }
}

legsync::Vector2 vector2(const double (&v)[2]) noexcept { return {v[0], v[1]}; }

void copy(const legsync::Vector2& from, double (&to)[2]) noexcept {
  to[0] = from[0];
  to[1] = from[1];
}

}  // namespace

extern "C" {

int legsync_controller_create(const legsync_leg_parameters* leg, const legsync_smc_parameters* parameters,
                              legsync_controller** controller, char* error, size_t error_size) {
  constexpr const char* what = "legsync_controller_create";
  if (leg == nullptr || parameters == nullptr) {
    if (controller != nullptr) *controller = nullptr;
    return fail(error, error_size, LEGSYNC_ERROR_NULL_ARGUMENT, what,
                leg == nullptr ? "the leg parameters are NULL" : "the controller parameters are NULL");
  }
  return create(what, controller, error, error_size, [&] {
    legsync::PhysicalLegParameters physical;
    physical.m1 = leg->m1;
    physical.l1 = leg->l1;
    physical.lc1 = leg->lc1;
    physical.I1 = leg->I1;
    physical.me = leg->me;
    physical.lce = leg->lce;
    physical.Ie = leg->Ie;
    physical.delta_e = leg->delta_e;
    physical.l2 = leg->l2;
    const legsync::LegModel model = legsync::LegModel::from_physical(physical, leg->gravity);

    legsync::SlidingModeParameters smc;
    smc.lambda = vector2(parameters->lambda);
    smc.switching = switching(parameters->switching);
    smc.boundary_layer = parameters->boundary_layer;
    smc.gain = gain_type(parameters->gain);
    smc.k = vector2(parameters->k);
    smc.pbar = {parameters->pbar[0], parameters->pbar[1], parameters->pbar[2], parameters->pbar[3]};
    smc.xi = parameters->xi;
    return new legsync_controller{legsync::SlidingModeController(model, smc)};
  });
}

int legsync_controller_create_from_scenario(const char* scenario_path, const char* leg,
                                            legsync_controller** controller, char* error, size_t error_size) {
  constexpr const char* what = "legsync_controller_create_from_scenario";
  if (scenario_path == nullptr || leg == nullptr) {
    if (controller != nullptr) *controller = nullptr;
    return fail(error, error_size, LEGSYNC_ERROR_NULL_ARGUMENT, what,
                scenario_path == nullptr ? "the scenario path is NULL" : "the leg name is NULL");
  }
  const std::string_view name(leg);
  if (name != "master" && name != "slave") {
    if (controller != nullptr) *controller = nullptr;
    return fail(error, error_size, LEGSYNC_ERROR_INVALID_ARGUMENT, what,
                "leg must be \"master\" or \"slave\"");
  }
  return create(what, controller, error, error_size, [&] {
    // The reader validates the whole scenario, its path included.
    const legsync::Scenario scenario = legsync::read_scenario_file(scenario_path);
    return new legsync_controller{
        legsync::SlidingModeController(name == "master" ? scenario.master : scenario.slave)};
  });
}

int legsync_controller_update(const legsync_controller* controller, const legsync_joint_state* state,
                              const legsync_joint_reference* reference, legsync_controller_output* output) {
  if (controller == nullptr || state == nullptr || reference == nullptr || output == nullptr) {
    return LEGSYNC_ERROR_NULL_ARGUMENT;
  }
  legsync::MeasuredJointState measured;
  measured.q = vector2(state->q);
  measured.dq = vector2(state->dq);
  legsync::JointReference ref;
  ref.q = vector2(reference->q);
  ref.dq = vector2(reference->dq);
  ref.ddq = vector2(reference->ddq);
  const legsync::ControllerOutput out = controller->controller.update(measured, ref);
  copy(out.torque, output->torque);
  copy(out.details.error, output->error);
  copy(out.details.sigma, output->sigma);
  copy(out.details.gain, output->gain);
  output->status = static_cast<int32_t>(out.status);
  return output->status;
}

void legsync_controller_destroy(legsync_controller* controller) { delete controller; }

const char* legsync_version(void) { return legsync::version(); }

const char* legsync_status_name(int status) {
  switch (status) {
    case LEGSYNC_OK:
      return "ok";
    case LEGSYNC_SATURATED:
      return "saturated";
    case LEGSYNC_NON_FINITE_INPUT:
      return "non_finite_input";
    case LEGSYNC_NON_FINITE_OUTPUT:
      return "non_finite_output";
    case LEGSYNC_ERROR_NULL_ARGUMENT:
      return "null_argument";
    case LEGSYNC_ERROR_INVALID_ARGUMENT:
      return "invalid_argument";
    case LEGSYNC_ERROR_SCENARIO:
      return "scenario";
    case LEGSYNC_ERROR_OUT_OF_MEMORY:
      return "out_of_memory";
    case LEGSYNC_ERROR_INTERNAL:
      return "internal";
    default:
      return "unknown";
  }
}

}  // extern "C"
