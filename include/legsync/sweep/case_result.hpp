// One case of a sweep run in full (legsync::simulate and legsync::compute_metrics, as
// `legsync run` does), its result, and the small JSON file that keeps it for resuming.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "legsync/metrics/gait_metrics.hpp"
#include "legsync/metrics/sync_metrics.hpp"
#include "legsync/sim/dense_step.hpp"
#include "legsync/sweep/sweep_cases.hpp"
#include "legsync/sweep/sweep_spec.hpp"

namespace legsync {

enum class CaseStatus {
  ok,       ///< ran to the end: metrics and statistics hold its measures
  failed,   ///< the run stopped mid-way (IntegrationError: a non-finite state, a step budget, ...)
  invalid,  ///< the case's scenario was refused before running (ScenarioError: a value out of range, ...)
};

struct CaseResult {
  std::size_t index = 0;       ///< SweepCase::index
  std::vector<double> values;  ///< SweepCase::values
  CaseStatus status = CaseStatus::failed;
  /// failed or invalid: why (the error's message, which names the key, or the time and state).
  std::string message;
  /// ok: validate()'s warnings of the case's scenario (e.g. a pbar that no longer bounds |p|).
  std::vector<std::string> warnings;
  std::optional<RunMetrics> metrics;  ///< present when ok
  /// ok, and the scenario compares the slave with the person's other leg (trajectory.compare):
  /// how close it came (summary.json's "other_leg"); absent without a row after the warm-up.
  std::optional<OtherLegMetrics> other_leg;
  IntegratorStatistics statistics;  ///< the run's counters (ok only, zero otherwise)
  /// The case's wall time, reading its scenario, simulating and measuring, s. The only
  /// number of a result that is not a function of the case alone.
  double wall_time_s = 0.0;
  /// Read from an earlier run's result file by run_sweep, not run now.
  bool resumed = false;
};

/// Runs one case in full: case_scenario, simulate and compute_metrics. Never throws for a bad
/// case: a scenario the reader refuses becomes status invalid, a run that fails (or any other
/// exception) status failed, with the error's message. Only std::bad_alloc while recording a
/// failure can escape. The result depends only on the spec and the case, not on the thread or
/// process that runs it.
[[nodiscard]] CaseResult run_case(const SweepSpec& spec, const SweepCase& sweep_case);

/// The case's measure for the figures: the slave's sync time of a joint, or the later of
/// both; nullopt when the case is not ok or did not synchronize.
[[nodiscard]] std::optional<double> sync_time_of(const CaseResult& result, SyncTimeMeasure measure);

/// The result as one line of JSON (no newline inside; every number the shortest decimal that
/// reads back to the same double), tagged with the spec's hash: the per-case result file
/// cases/<index>/result.json, and what MPI ranks send to rank 0.
[[nodiscard]] std::string format_case_result(const CaseResult& result, std::string_view spec_hash);

/// Reads format_case_result's text back, bit for bit. Throws std::invalid_argument when the
/// text is not such a result or its hash is not `spec_hash`.
[[nodiscard]] CaseResult parse_case_result(std::string_view text, std::string_view spec_hash);

[[nodiscard]] std::string_view to_string(CaseStatus status) noexcept;

}  // namespace legsync
