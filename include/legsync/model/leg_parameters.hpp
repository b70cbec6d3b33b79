// Leg parameters in physical and in base (dynamic) form (MODEL.md, "Dynamics").
#pragma once

#include <Eigen/Core>

namespace legsync {

/// Standard gravity used by MODEL.md, m/s^2.
inline constexpr double kStandardGravity = 9.81;

/// Physical link parameters of a planar two-link leg (MODEL.md, "Dynamics").
struct PhysicalLegParameters {
  double m1 = 0.0;       ///< thigh mass, kg
  double l1 = 0.0;       ///< thigh length (hip to knee), m
  double lc1 = 0.0;      ///< hip to thigh centre of mass, m
  double I1 = 0.0;       ///< thigh inertia about its centre of mass, kg m^2
  double me = 0.0;       ///< shank (with passive foot) mass, kg
  double lce = 0.0;      ///< knee to shank centre of mass, m
  double Ie = 0.0;       ///< shank inertia about its centre of mass, kg m^2
  double delta_e = 0.0;  ///< angle from the shank axis to its centre of mass, clockwise, rad
  double l2 = 0.0;       ///< shank length (knee to foot), m; kinematics only
};

/// Base parameters: the paper's p = [alpha beta epsilon eta] plus rho1, rho2 (MODEL.md).
struct BaseLegParameters {
  double alpha = 0.0;    ///< I1 + m1 lc1^2 + Ie + me lce^2 + me l1^2, kg m^2
  double beta = 0.0;     ///< Ie + me lce^2, kg m^2
  double epsilon = 0.0;  ///< me l1 lce cos(delta_e), kg m^2
  double eta = 0.0;      ///< me l1 lce sin(delta_e), kg m^2
  double rho1 = 0.0;     ///< m1 lc1 l1 - I1 - m1 lc1^2, kg m^2
  double rho2 = 0.0;     ///< g / l1, 1/s^2
  double l1 = 0.0;       ///< thigh length, m
  double l2 = 0.0;       ///< shank length, m

  /// p = [alpha, beta, epsilon, eta], the vector the dynamics are linear in.
  [[nodiscard]] Eigen::Vector4d p() const { return {alpha, beta, epsilon, eta}; }
};

/// The base parameters of a physical leg under gravity `gravity` (MODEL.md, "Dynamics").
[[nodiscard]] BaseLegParameters base_parameters(const PhysicalLegParameters& leg,
                                                double gravity = kStandardGravity);

}  // namespace legsync
