// The constant gains of paper eq. 28 from bounds on |p| and |Y| (MODEL.md, "Sliding-mode
// control"; erratum 6).
#pragma once

#include <string>
#include <vector>

#include "legsync/control/sliding_mode.hpp"
#include "legsync/model/leg_model.hpp"
#include "legsync/trajectory/joint_reference.hpp"

namespace legsync {

/// Element-wise bounds Ybar_nj >= |Y_nj| and wbar_n >= |w_n| over a set of instants.
struct RegressorBound {
  Matrix24 Ybar = Matrix24::Zero();
  Vector2 wbar = Vector2::Zero();
  /// Widens the bound to include one evaluation of the regressor.
  void include(const Regressor& r) noexcept {
    Ybar = Ybar.cwiseMax(r.Y.cwiseAbs());
    wbar = wbar.cwiseMax(r.w.cwiseAbs());
  }
};

/// The bound of |Y|, |w| of a leg that follows `path` exactly: q = q_d, dq = dq_r = dq_d,
/// ddq_r = ddq_d (zero tracking error), the "along a path" bound of eq. 28.
[[nodiscard]] RegressorBound regressor_bound_along(const LegModel& leg,
                                                   const std::vector<JointReference>& path);

/// k_n = sum_j Ybar_nj pbar_j + wbar_n + xi (paper eq. 28, with the w term of erratum 4), N m.
[[nodiscard]] inline Vector2 eq28_gains(const RegressorBound& bound, const Vector4& pbar,
                                        double xi) noexcept {
  return (bound.Ybar * pbar + bound.wbar).array() + xi;
}

/// A base parameter that the controller's pbar does not bound (MODEL.md, erratum 6).
struct UnboundedParameter {
  int index;         ///< 0..3 into p = [alpha beta epsilon eta]
  std::string name;  ///< "alpha", "beta", "epsilon" or "eta"
  double magnitude;  ///< |p_j| of the leg, kg m^2
  double bound;      ///< pbar_j, kg m^2
};

/// The entries j with |p_j| > pbar_j: where the eq. 28 guarantee does not hold.
[[nodiscard]] std::vector<UnboundedParameter> unbounded_parameters(const LegModel& leg, const Vector4& pbar);

/// The bounds used when a constant-gain controller gives none: pbar = |p| + 0.5 and
/// xi = 0.1, the margins behind the paper scenario's gains (SCENARIO.md).
[[nodiscard]] inline Vector4 default_pbar(const LegModel& leg) { return leg.p().cwiseAbs().array() + 0.5; }
inline constexpr double kDefaultXi = 0.1;

}  // namespace legsync
