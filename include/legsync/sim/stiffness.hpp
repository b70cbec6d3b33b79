// Stability as a diagnosis: how stiff the closed loop is, and the largest step a fixed-step
// integrator, or the period a sampled controller, may take before it goes unstable.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "legsync/scenario/scenario.hpp"
#include "legsync/sim/output_row.hpp"
#include "legsync/sim/stiffness_report.hpp"

namespace legsync {

class ClosedLoop;

/// Along the desired path with both legs on their references (sigma = 0: inside the
/// boundary layer, where the loop is stiffest), at `points` instants over the run; needs no
/// simulation. The slave depends on the master but not the other way round, so the
/// Jacobian is block-triangular and its eigenvalues are each leg's own: anti-phase has the
/// same ones as phase, at shifted times, and is analysed as phase.
/// `sampled_controller = false` skips the zero-order-hold analysis (its matrix exponentials are
/// most of the cost) and leaves sampled_controller_max_period infinite.
[[nodiscard]] StiffnessReport stiffness_along_path(const Scenario& scenario, int points = 200,
                                                   bool sampled_controller = true);

/// At (up to `points`) of the states of `rows`, with the run's own closed loop (whose
/// history must still hold the run's past, for anti-phase).
[[nodiscard]] StiffnessReport stiffness_at_rows(const ClosedLoop& loop, std::span<const OutputRow> rows,
                                                int points, std::string where);

/// A warning when a controller sampled at `rate_hz` (zero-order hold) is slower than the
/// report's stability limit, naming the numbers; empty when fine.
[[nodiscard]] std::vector<std::string> controller_rate_warnings(const StiffnessReport& report,
                                                                double rate_hz);

/// Warnings for the scenario's own fixed step (rk4), naming the numbers; empty when fine.
[[nodiscard]] std::vector<std::string> stability_warnings(const Scenario& scenario,
                                                          const StiffnessReport& report);

}  // namespace legsync
