#include "legsync/control/gain_design.hpp"

namespace legsync {

RegressorBound regressor_bound_along(const LegModel& leg, const std::vector<JointReference>& path) {
  RegressorBound bound;
  for (const JointReference& point : path) {
    bound.include(regressor(leg, JointTrig(point.q), point.dq, point.dq, point.ddq));
  }
  return bound;
}

std::vector<UnboundedParameter> unbounded_parameters(const LegModel& leg, const Vector4& pbar) {
  static const char* const names[] = {"alpha", "beta", "epsilon", "eta"};
  std::vector<UnboundedParameter> result;
  const Vector4 p = leg.p();
  for (int j = 0; j < 4; ++j) {
    if (std::abs(p[j]) > pbar[j]) result.push_back({j, names[j], std::abs(p[j]), pbar[j]});
  }
  return result;
}

}  // namespace legsync
