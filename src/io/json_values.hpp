// JSON values shared by the library's result files (summary.json, loop_summary.json): one
// place for how vectors, optional times and the run metrics are written.
#pragma once

#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <optional>

#include "legsync/metrics/gait_metrics.hpp"
#include "legsync/metrics/sync_metrics.hpp"

namespace legsync::internal {

/// [v0, v1, ...].
template <int N>
[[nodiscard]] nlohmann::json json_array(const Eigen::Matrix<double, N, 1>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < N; ++i) out.push_back(v[i]);
  return out;
}

/// A number, or null when absent.
[[nodiscard]] inline nlohmann::json json_optional(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

/// [t1, t2] with null for a joint that never got there.
[[nodiscard]] inline nlohmann::json json_times(const std::array<std::optional<double>, 2>& t) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& value : t) out.push_back(json_optional(value));
  return out;
}

/// SCENARIO.md's metric keys (sync_time, tracking_time, rms_es, rms_em, max_abs_tau_m,
/// max_abs_tau_s) and the per-joint tolerances they were measured with (sync_tolerance_rad,
/// tracking_tolerance_rad), into `out`: a run's summary and a sweep's case result alike.
inline void add_run_metrics(nlohmann::json& out, const RunMetrics& metrics) {
  out["sync_time"] = json_times(metrics.sync_time);
  out["tracking_time"] = json_times(metrics.tracking_time);
  out["rms_es"] = json_array(metrics.rms_es);
  out["rms_em"] = json_array(metrics.rms_em);
  out["max_abs_tau_m"] = json_array(metrics.max_abs_tau_m);
  out["max_abs_tau_s"] = json_array(metrics.max_abs_tau_s);
  out["sync_tolerance_rad"] = json_array(metrics.sync_tolerance);
  out["tracking_tolerance_rad"] = json_array(metrics.tracking_tolerance);
}

/// add_run_metrics, and the scenario's `metrics.sync_tolerance` as it was given (a result
/// file's summary: summary.json, loop_summary.json).
inline void add_metrics(nlohmann::json& out, const RunMetrics& metrics, double sync_tolerance) {
  add_run_metrics(out, metrics);
  out["sync_tolerance"] = sync_tolerance;
}

/// A gait run's comparison with the person's other leg (summary.json's "other_leg", a sweep
/// case's too): scored_from_s, period_s (null without one), rows, rms_slave_rad and
/// rms_reference_rad.
[[nodiscard]] inline nlohmann::json json_other_leg(const OtherLegMetrics& other) {
  return {{"scored_from_s", other.scored_from},
          {"period_s", json_optional(other.period)},
          {"rows", other.rows},
          {"rms_slave_rad", json_array(other.rms_slave)},
          {"rms_reference_rad", json_array(other.rms_reference)}};
}

}  // namespace legsync::internal
