// The scenario's integrator over one stretch of a run, for simulate.cpp and
// sampled_simulation.cpp: one switch over IntegratorKind, so that a method is added in one
// place. Internal to the library, not installed.
#pragma once

#include <optional>

#include "legsync/scenario/scenario.hpp"
#include "legsync/sim/dormand_prince.hpp"
#include "legsync/sim/rodas3.hpp"
#include "legsync/sim/rodas4.hpp"
#include "legsync/sim/rosenbrock23.hpp"
#include "legsync/sim/runge_kutta4.hpp"

namespace legsync::internal {

/// Integrates `x` from t0 to t1 with `kind`: the explicit methods on `system` (dopri5 with
/// `adaptive`, rk4 at `fixed_step`, which a scenario with rk4 always has), the Rosenbrock
/// methods on `linearized` (a system that also has linearize(); it may be `system` itself)
/// with `adaptive`. `on_step` gets each accepted step's dense output.
template <int N, class System, class LinearizedSystem, class Observer>
void integrate_with(IntegratorKind kind, System& system, LinearizedSystem& linearized, StateVector<N>& x,
                    double t0, double t1, const AdaptiveOptions& adaptive,
                    const std::optional<double>& fixed_step, IntegratorStatistics& stats, Observer& on_step) {
  switch (kind) {
    case IntegratorKind::dopri5:
      integrate_dopri5<N>(system, x, t0, t1, adaptive, stats, on_step);
      break;
    case IntegratorKind::rosenbrock23:
      integrate_rosenbrock23<N>(linearized, x, t0, t1, adaptive, stats, on_step);
      break;
    case IntegratorKind::rodas4:
      integrate_rodas4<N>(linearized, x, t0, t1, adaptive, stats, on_step);
      break;
    case IntegratorKind::rodas3:
      integrate_rodas3<N>(linearized, x, t0, t1, adaptive, stats, on_step);
      break;
    case IntegratorKind::rk4:
      integrate_rk4<N>(system, x, t0, t1, *fixed_step, stats, on_step);
      break;
  }
}

}  // namespace legsync::internal
