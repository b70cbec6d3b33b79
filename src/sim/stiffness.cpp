#include "legsync/sim/stiffness.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <sstream>
#include <unsupported/Eigen/MatrixFunctions>

#include "legsync/sim/closed_loop.hpp"

namespace legsync {
namespace {

using Complex = std::complex<double>;

/// The largest h with |R(h lambda)| <= 1 for one eigenvalue with Re lambda < 0, where R is
/// a method's stability function; the region is assumed connected along the ray.
template <class Stability>
double largest_stable_step(Complex lambda, Stability&& R) {
  double low = 0.0, high = 1.0 / std::abs(lambda);
  while (std::abs(R(high * lambda)) <= 1.0 && high < 1e6) high *= 2.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (low + high);
    (std::abs(R(mid * lambda)) <= 1.0 ? low : high) = mid;
  }
  return low;
}

Complex rk4_stability(Complex z) { return 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0))); }
Complex euler_stability(Complex z) { return 1.0 + z; }

/// The spectral radius of the zero-order-hold map over period T of x' = A x + B x_held.
double sampled_spectral_radius(const ClosedLoopJacobian& A, const ClosedLoopJacobian& B, double T) {
  Eigen::Matrix<double, 16, 16> M = Eigen::Matrix<double, 16, 16>::Zero();
  M.topLeftCorner<8, 8>() = A * T;
  M.topRightCorner<8, 8>() = B * T;
  const Eigen::Matrix<double, 16, 16> E = M.exp();
  const ClosedLoopJacobian map = E.topLeftCorner<8, 8>() + E.topRightCorner<8, 8>();
  return map.eigenvalues().cwiseAbs().maxCoeff();
}

/// The largest period for which holding the torques does not make the loop grow faster
/// than the continuous loop itself: spectral radius <= max(1, e^(T alpha)) (1 + 1e-6), alpha
/// the largest real part of the continuous loop's eigenvalues (a thigh above the horizontal
/// is unstable on its own, and not the sampling's fault). A scan up a log grid to the first
/// period that fails, then bisection.
double largest_stable_period(const ClosedLoopJacobian& A, const ClosedLoopJacobian& B, double alpha) {
  const auto stable = [&](double T) {
    return sampled_spectral_radius(A, B, T) <= std::max(1.0, std::exp(T * alpha)) * (1.0 + 1e-6);
  };
  double low = 0.0, high = 1e-6;
  while (high <= 10.0 && stable(high)) {
    low = high;
    high *= 1.5;
  }
  if (high > 10.0) return low;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (low + high);
    (stable(mid) ? low : high) = mid;
  }
  return low;
}

class Analysis {
 public:
  Analysis(const ClosedLoop& loop, std::string where, bool sampled_controller = true)
      : loop_(loop), sampled_controller_(sampled_controller) {
    report_.where = std::move(where);
    report_.rk4_max_step = report_.euler_max_step = report_.sampled_controller_max_period =
        std::numeric_limits<double>::infinity();
  }

  void examine(double t, const ClosedLoopState& x) {
    ClosedLoopJacobian passive, feedback;
    ClosedLoopState ignored;
    loop_.linearize_split(t, x, passive, feedback, ignored);
    const ClosedLoopJacobian J = passive + feedback;
    const Eigen::Matrix<Complex, 8, 1> eigenvalues = J.eigenvalues();
    double alpha = -std::numeric_limits<double>::infinity();
    for (const Complex& lambda : eigenvalues) alpha = std::max(alpha, lambda.real());
    for (const Complex& lambda : eigenvalues) {
      if (lambda.real() >= 0.0) continue;
      if (lambda.real() < report_.fastest_eigenvalue.real()) {
        report_.fastest_eigenvalue = lambda;
        report_.time_of_fastest = t;
      }
      report_.rk4_max_step = std::min(report_.rk4_max_step, largest_stable_step(lambda, rk4_stability));
      report_.euler_max_step = std::min(report_.euler_max_step, largest_stable_step(lambda, euler_stability));
    }
    if (sampled_controller_) {
      report_.sampled_controller_max_period =
          std::min(report_.sampled_controller_max_period, largest_stable_period(passive, feedback, alpha));
    }
    ++report_.points;
  }

  [[nodiscard]] StiffnessReport report() const { return report_; }

 private:
  const ClosedLoop& loop_;
  bool sampled_controller_;
  StiffnessReport report_;
};

}  // namespace

StiffnessReport stiffness_along_path(const Scenario& scenario, int points, bool sampled_controller) {
  Scenario in_phase = scenario;
  in_phase.sync.mode = SyncMode::phase;
  const MasterTrajectory trajectory = make_trajectory(in_phase);
  const ClosedLoop loop(in_phase, trajectory, nullptr);
  Analysis analysis(loop, "along the desired path, both legs on their references", sampled_controller);
  for (int k = 0; k < points; ++k) {
    const double t = scenario.simulation.duration * (k + 0.5) / points;
    const JointReference path = trajectory.evaluate(t).joints;
    ClosedLoopState x;
    x << path.q, path.dq, path.q, path.dq;
    analysis.examine(t, x);
  }
  return analysis.report();
}

StiffnessReport stiffness_at_rows(const ClosedLoop& loop, std::span<const OutputRow> rows, int points,
                                  std::string where) {
  Analysis analysis(loop, std::move(where));
  const std::size_t stride =
      std::max<std::size_t>(1, rows.size() / static_cast<std::size_t>(std::max(points, 1)));
  for (std::size_t i = 0; i < rows.size(); i += stride) {
    const OutputRow& row = rows[i];
    ClosedLoopState x;
    x << row.qm, row.dqm, row.qs, row.dqs;
    analysis.examine(row.t, x);
  }
  return analysis.report();
}

std::vector<std::string> controller_rate_warnings(const StiffnessReport& report, double rate_hz) {
  std::vector<std::string> warnings;
  const double period = 1.0 / rate_hz;
  if (period > report.sampled_controller_max_period) {
    std::ostringstream out;
    out.precision(3);
    out << "a controller at " << rate_hz << " Hz holds its torque for " << period * 1e3
        << " ms, beyond the sampled loop's stability limit of " << report.sampled_controller_max_period * 1e3
        << " ms " << report.where << " (fastest eigenvalue " << report.fastest_eigenvalue.real()
        << " 1/s): it will chatter at its gain limit instead of sliding; run at least "
        << 1.0 / report.sampled_controller_max_period << " Hz or lower k / boundary_layer";
    warnings.push_back(out.str());
  }
  return warnings;
}

std::vector<std::string> stability_warnings(const Scenario& scenario, const StiffnessReport& report) {
  std::vector<std::string> warnings;
  const SimulationSettings& sim = scenario.simulation;
  if (sim.integrator == IntegratorKind::rk4 && sim.step && *sim.step > report.rk4_max_step) {
    std::ostringstream out;
    out.precision(3);
    out << "simulation.step = " << *sim.step << " s is beyond RK4's stability limit of "
        << report.rk4_max_step << " s " << report.where << " (fastest eigenvalue "
        << report.fastest_eigenvalue.real() << " 1/s at t = " << report.time_of_fastest
        << " s): the run will go unstable or chatter; take a smaller step or integrator = \"rosenbrock23\"";
    warnings.push_back(out.str());
  }
  return warnings;
}

}  // namespace legsync
