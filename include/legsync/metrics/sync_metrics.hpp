// Synchronization and tracking measures of a run (MODEL.md, "Synchronization measures";
// SCENARIO.md, "Rules that make runs comparable").
#pragma once

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "legsync/sim/output_row.hpp"

namespace legsync {

/// The first output time after the last row where |error| >= tolerance; 0 when no row is;
/// nullopt when the last row is (never settled).
[[nodiscard]] std::optional<double> settling_time(std::span<const double> time, std::span<const double> error,
                                                  double tolerance);

/// fraction x half the peak-to-peak range of `signal` over the run.
[[nodiscard]] double amplitude_tolerance(std::span<const double> signal, double fraction);

struct RunMetrics {
  std::array<std::optional<double>, 2> sync_time;      ///< slave vs its reference, s
  std::array<std::optional<double>, 2> tracking_time;  ///< master vs desired, s
  Vector2 sync_tolerance;                              ///< the absolute tolerances used for sync_time, rad
  Vector2 tracking_tolerance;                          ///< the same for tracking_time, rad
  Vector2 rms_es, rms_em;                              ///< RMS over the rows, rad
  Vector2 max_abs_tau_m, max_abs_tau_s;                ///< N m
};

/// The measures of SCENARIO.md over the output rows; `sync_tolerance` is the fraction of
/// each joint signal's amplitude (metrics.sync_tolerance).
[[nodiscard]] RunMetrics compute_metrics(std::span<const OutputRow> rows, double sync_tolerance);

}  // namespace legsync
