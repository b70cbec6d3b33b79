#include "legsync/model/leg_model.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace legsync {
namespace {

void require(bool condition, const char* parameter, double value, const char* expected) {
  if (condition) return;
  std::ostringstream message;
  message.precision(17);
  message << parameter << " = " << value << ": expected " << expected;
  throw LegParameterError(parameter, message.str());
}

void require_finite(const char* parameter, double value) {
  require(std::isfinite(value), parameter, value, "a finite number");
}

}  // namespace

BaseLegParameters base_parameters(const PhysicalLegParameters& leg, double gravity) {
  BaseLegParameters base;
  base.alpha =
      leg.I1 + leg.m1 * leg.lc1 * leg.lc1 + leg.Ie + leg.me * leg.lce * leg.lce + leg.me * leg.l1 * leg.l1;
  base.beta = leg.Ie + leg.me * leg.lce * leg.lce;
  base.epsilon = leg.me * leg.l1 * leg.lce * std::cos(leg.delta_e);
  base.eta = leg.me * leg.l1 * leg.lce * std::sin(leg.delta_e);
  base.rho1 = leg.m1 * leg.lc1 * leg.l1 - leg.I1 - leg.m1 * leg.lc1 * leg.lc1;
  base.rho2 = gravity / leg.l1;
  base.l1 = leg.l1;
  base.l2 = leg.l2;
  return base;
}

LegModel LegModel::from_physical(const PhysicalLegParameters& physical, double gravity) {
  const std::pair<const char*, double> all[] = {
      {"m1", physical.m1}, {"l1", physical.l1},           {"lc1", physical.lc1},
      {"I1", physical.I1}, {"me", physical.me},           {"lce", physical.lce},
      {"Ie", physical.Ie}, {"delta_e", physical.delta_e}, {"l2", physical.l2}};
  for (const auto& [name, value] : all) require_finite(name, value);
  require_finite("gravity", gravity);
  require(physical.m1 >= 0.0, "m1", physical.m1, "a mass >= 0 kg");
  require(physical.me >= 0.0, "me", physical.me, "a mass >= 0 kg");
  require(physical.l1 > 0.0, "l1", physical.l1, "a length > 0 m");
  require(physical.l2 > 0.0, "l2", physical.l2, "a length > 0 m");
  require(physical.lc1 > 0.0, "lc1", physical.lc1, "a length > 0 m");
  require(physical.lce > 0.0, "lce", physical.lce, "a length > 0 m");
  require(physical.I1 >= 0.0, "I1", physical.I1, "an inertia >= 0 kg m^2");
  require(physical.Ie >= 0.0, "Ie", physical.Ie, "an inertia >= 0 kg m^2");
  if (!(physical.Ie + physical.me * physical.lce * physical.lce > 0.0)) {
    // Two parameters are at fault together: name the leg, not one of them.
    throw LegParameterError("",
                            "beta = Ie + me lce^2 = 0: expected > 0 (a shank with neither mass nor "
                            "inertia has no dynamics)");
  }
  try {
    LegModel model = from_base(base_parameters(physical, gravity));
    model.physical_ = physical;
    return model;
  } catch (const LegParameterError& error) {
    // A base-form refusal would name a key the physical form does not have: name the leg.
    throw LegParameterError("", std::string("the physical parameters give ") + error.what());
  }
}

LegModel LegModel::from_base(const BaseLegParameters& base) {
  const std::pair<const char*, double> all[] = {
      {"alpha", base.alpha}, {"beta", base.beta}, {"epsilon", base.epsilon}, {"eta", base.eta},
      {"rho1", base.rho1},   {"rho2", base.rho2}, {"l1", base.l1},           {"l2", base.l2}};
  for (const auto& [name, value] : all) require_finite(name, value);
  require(base.l1 > 0.0, "l1", base.l1, "a length > 0 m");
  require(base.l2 > 0.0, "l2", base.l2, "a length > 0 m");
  require(base.beta > 0.0, "beta", base.beta, "> 0 kg m^2 (H22 = beta must be positive)");
  // det H(q) = alpha beta - beta^2 - (epsilon c2 + eta s2)^2 >= alpha beta - beta^2 - r^2,
  // r^2 = epsilon^2 + eta^2, with equality at some q2: H is positive definite for every q
  // exactly when this margin is positive.
  const double margin =
      base.alpha * base.beta - base.beta * base.beta - base.epsilon * base.epsilon - base.eta * base.eta;
  const double scale = base.alpha * base.beta;
  if (!(margin > 1e-12 * std::abs(scale))) {
    std::ostringstream message;
    message.precision(17);
    message << "alpha = " << base.alpha << ", beta = " << base.beta << ", epsilon = " << base.epsilon
            << ", eta = " << base.eta
            << ": the inertia matrix H(q) is not positive definite for every q (expected alpha beta "
               "- beta^2 - epsilon^2 - eta^2 > 0; here it is "
            << margin << ")";
    throw LegParameterError("", message.str());
  }
  return LegModel(base);
}

}  // namespace legsync
