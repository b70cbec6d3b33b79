// The immutable, validated model of one leg (the Pinocchio/MuJoCo "model" half).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

#include "legsync/model/leg_parameters.hpp"

namespace legsync {

/// An invalid leg parameter; `parameter()` names it ("me", "l1", ...) or is empty when the
/// parameters are only wrong together (H not positive definite).
class LegParameterError : public std::invalid_argument {
 public:
  LegParameterError(std::string parameter, const std::string& message)
      : std::invalid_argument(message), parameter_(std::move(parameter)) {}
  [[nodiscard]] const std::string& parameter() const noexcept { return parameter_; }

 private:
  std::string parameter_;
};

/// A validated planar two-link leg. Construct with `from_physical` or `from_base`; both
/// throw LegParameterError naming the offending parameter. Immutable afterwards, so
/// one model may be shared by any number of workspaces and threads.
class LegModel {
 public:
  /// Validates masses >= 0, lengths > 0, inertias >= 0, finite values, and that H(q) is
  /// positive definite for every q; derives the base parameters.
  static LegModel from_physical(const PhysicalLegParameters& physical, double gravity = kStandardGravity);
  /// Validates finite values, l1, l2 > 0, beta > 0 and alpha beta - beta^2 - epsilon^2 -
  /// eta^2 > 0 (H positive definite for every q).
  static LegModel from_base(const BaseLegParameters& base);

  [[nodiscard]] const BaseLegParameters& base() const { return base_; }
  /// The physical parameters when the model was built from them.
  [[nodiscard]] const std::optional<PhysicalLegParameters>& physical() const { return physical_; }
  [[nodiscard]] Eigen::Vector4d p() const { return base_.p(); }
  [[nodiscard]] double l1() const { return base_.l1; }
  [[nodiscard]] double l2() const { return base_.l2; }
  /// alpha - beta + rho1 = (m1 lc1 + me l1) l1 for a physical leg, kg m^2.
  [[nodiscard]] double gravity_moment() const { return base_.alpha - base_.beta + base_.rho1; }

 private:
  explicit LegModel(const BaseLegParameters& base) : base_(base) {}
  BaseLegParameters base_;
  std::optional<PhysicalLegParameters> physical_;
};

}  // namespace legsync
