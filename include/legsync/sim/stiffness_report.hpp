// What the stiffness diagnosis found (legsync/sim/stiffness.hpp computes it).
#pragma once

#include <complex>
#include <string>

namespace legsync {

struct StiffnessReport {
  /// The eigenvalue of the closed loop's Jacobian with the most negative real part over the
  /// points examined, 1/s.
  std::complex<double> fastest_eigenvalue{0.0, 0.0};
  double time_of_fastest = 0.0;  ///< s
  /// Largest stable step of classic RK4 (|R(h lambda)| <= 1 for every eigenvalue with a
  /// negative real part, at every point), s.
  double rk4_max_step = 0.0;
  /// The same for explicit (forward) Euler, s.
  double euler_max_step = 0.0;
  /// Largest period of a controller whose torques are sampled and held (zero-order hold)
  /// for which the linearized closed loop stays stable, s: the spectral radius of the
  /// sampled map exp([[A, B], [0, 0]] T) stays <= 1, with A the legs' dynamics under held
  /// torques and B the torques' feedback.
  double sampled_controller_max_period = 0.0;
  int points = 0;     ///< how many states were examined
  std::string where;  ///< "along the desired path" or "along the run"
};

}  // namespace legsync
