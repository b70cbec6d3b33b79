// The integrator comparison behind `legsync bench` (issue 4): legsync's own integrators
// against Boost.Odeint's controlled dense-output Dormand-Prince and SUNDIALS CVODE (Adams,
// and BDF with the closed loop's analytic Jacobian), all on the same right-hand side
// (legsync::ClosedLoop::operator()), each timed (median of many repetitions), counted
// (right-hand-side and Jacobian evaluations, steps) and measured against a tight-tolerance
// reference. Not part of the library: it lives in bench/ with the solvers it compares.
//
// Adding a scenario is one entry in bench_scenarios(); adding a method is one entry in
// comparison_methods().
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "legsync/scenario/scenario.hpp"
#include "legsync/sim/output_row.hpp"
#include "legsync/trajectory/circle.hpp"

namespace legsync::bench {

/// How one run of a method is set up.
struct MethodSettings {
  double rtol = 0.0;      ///< adaptive methods
  double atol = 0.0;      ///< adaptive methods, rad and rad/s
  double max_step = 0.0;  ///< s, adaptive methods; 0: none
  double step = 0.0;      ///< s, fixed-step methods
};

/// One run of a method over a whole scenario.
struct MethodRun {
  /// At the scenario's output times (output_times()), from the method's dense output, made by
  /// ClosedLoop::observe like simulate()'s rows, for every method without the regressor bounds
  /// (SimulationOptions::regressor_bounds = false): SCENARIO.md's rows.
  OutputRows rows;
  long rhs_evaluations = 0;       ///< calls of ClosedLoop::operator()
  long jacobian_evaluations = 0;  ///< calls of ClosedLoop::jacobian (0: the method uses none)
  long steps = 0;                 ///< accepted steps
  long rejected_steps = 0;        ///< steps refused by error control (or, in CVODE, convergence)
  /// From the checked scenario and path to the rows in memory, like SimulationResult's
  /// wall_time_s: the closed loop, the solver's set-up, the integration and the rows.
  double wall_time_s = 0.0;
  double cpu_time_s = 0.0;  ///< the thread's CPU time over the same span (SimulationResult::cpu_time_s)
};

/// Runs a method over a whole scenario; `trajectory` is the scenario's checked path.
using RunFunction = std::function<MethodRun(const Scenario& scenario, const MasterTrajectory& trajectory,
                                            const MethodSettings&)>;

/// One method of the comparison.
struct Method {
  std::string name;  ///< e.g. "odeint dopri5"
  RunFunction run;
  /// A fixed-step method's step, s; an adaptive method (none) runs at every tolerance set.
  std::optional<double> fixed_step;
  /// Non-empty: every method's time is compared with this one's, in a ratio column of this
  /// name ("odeint": Boost.Odeint's dopri5, the table's base; "bdf": CVODE BDF).
  std::string baseline;
  std::string setup;  ///< how it is set up: nonlinear solver, Jacobian, error norm
};

/// The methods, in the order of the table: legsync's dopri5, rk4 (near its stability limit and
/// at a fifth of it) and rosenbrock23, all through legsync::simulate; Boost.Odeint's
/// dense-output Dormand-Prince (the baseline); CVODE Adams (fixed-point iteration), CVODE BDF
/// (Newton, dense LU, ClosedLoop::jacobian) and CVODE BDF with CVODE's own difference-quotient
/// Jacobian.
[[nodiscard]] std::vector<Method> comparison_methods();

/// legsync::simulate with scenario.simulation.integrator = kind, and the run's tolerances
/// (adaptive) or step (fixed-step): a legsync integrator as a comparison method.
[[nodiscard]] RunFunction legsync_integrator(IntegratorKind kind);

/// A scenario of the comparison and the tight-tolerance reference run it is measured against.
struct BenchScenario {
  std::string name;   ///< as `legsync bench --scenario NAME` takes it
  Scenario scenario;  ///< with the tolerances the comparison calls "scenario"
  /// The reference's folder under the reference directory; empty: none is stored, and the
  /// comparison computes one (compute_reference).
  std::string reference;
};

/// The scenarios: the paper scenario in phase ("paper", against paper-tight) and in
/// anti-phase ("paper-antiphase", 12 s like its reference), and the treadmill walking
/// scenario (scenarios/walking.toml: a recorded gait, anti-phase, computed reference).
[[nodiscard]] std::vector<BenchScenario> bench_scenarios();
/// Their names, in the same order, without loading them (for the command line's choices).
[[nodiscard]] std::vector<std::string> bench_scenario_names();

/// scenarios/ of the source tree this was built from.
[[nodiscard]] std::filesystem::path default_scenario_dir();

/// tests/data/reference of the source tree this was built from.
[[nodiscard]] std::filesystem::path default_reference_dir();

/// The joint angles and velocities of a reference run (timeseries.csv).
struct Reference {
  std::filesystem::path file;            ///< empty for a computed reference
  std::string description;               ///< how it was made, for a computed reference
  std::vector<double> t;                 ///< s
  std::vector<std::array<double, 8>> x;  ///< qm1 qm2 dqm1 dqm2 qs1 qs2 dqs1 dqs2
};
/// Reads a reference's timeseries.csv (legsync::CsvError when it is malformed).
[[nodiscard]] Reference read_reference(const std::filesystem::path& timeseries_csv);

/// A reference made in this process, for a scenario with none stored: Boost.Odeint's dopri5
/// (an integrator independent of legsync's) at rtol 1e-12, atol 1e-14 and the scenario's
/// largest step, on the same right-hand side, its rows every 10 output intervals. It measures
/// the integrators' error, not the model's.
[[nodiscard]] Reference compute_reference(const BenchScenario& scenario);

/// The largest differences from a reference at its rows.
struct ErrorSummary {
  double angle = 0.0;          ///< max |q - q_ref| over qm and qs, rad
  double velocity = 0.0;       ///< max |dq - dq_ref| over dqm and dqs, rad/s
  double angle_time = 0.0;     ///< where, s
  double velocity_time = 0.0;  ///< where, s
};
/// Compares `rows` (at output_dt) with the reference at the reference's times; throws
/// std::invalid_argument when a reference time is not one of the rows' times.
[[nodiscard]] ErrorSummary compare_with_reference(std::span<const OutputRow> rows, double output_dt,
                                                  const Reference& reference);

/// A set of tolerances every adaptive method runs at.
struct ToleranceSet {
  std::string name;  ///< "scenario" or "tight"
  /// 0: the scenario's own.
  double rtol = 0.0;
  double atol = 0.0;
};
/// The scenario's tolerances and a tight set (rtol 1e-8, atol 1e-10).
[[nodiscard]] std::vector<ToleranceSet> default_tolerance_sets();

struct ComparisonOptions {
  int repetitions = 21;  ///< timed runs per method; the median is reported
  bool csv = true;       ///< also time the time series files of the scenario's own run (CsvMeasurement)
  std::vector<ToleranceSet> tolerance_sets = default_tolerance_sets();
  /// Progress messages (stderr in `legsync bench`); may be empty.
  std::function<void(const std::string&)> progress;
};

/// The median and quartiles of repeated timings, s.
struct TimeStatistics {
  double median = 0.0;
  double first_quartile = 0.0;
  double third_quartile = 0.0;
  /// (third quartile - first quartile) / median: how much the repetitions varied.
  [[nodiscard]] double spread() const noexcept {
    return median > 0.0 ? (third_quartile - first_quartile) / median : 0.0;
  }
};
[[nodiscard]] TimeStatistics time_statistics(std::vector<double> times_s);

/// One method at one setting, measured.
struct Measurement {
  std::string method;
  std::string tolerance_set;  ///< the set's name, or "fixed step"
  std::string settings;       ///< "rtol 1e-3, atol 1e-6" or "h = 1e-4 s"
  std::string baseline;       ///< Method::baseline
  MethodSettings method_settings;
  long rhs_evaluations = 0, jacobian_evaluations = 0, steps = 0, rejected_steps = 0;
  std::vector<double> wall_times_s;  ///< the timed repetitions
  std::vector<double> cpu_times_s;   ///< their CPU times
  TimeStatistics wall, cpu;
  /// Per baseline (ScenarioComparison::baselines): the baseline's median time at the same
  /// tolerances (fixed step: the scenario's) / this one's; > 1 is faster than the baseline.
  std::vector<std::optional<double>> wall_ratio, cpu_ratio;
  ErrorSummary error;
  std::string failure;  ///< non-empty when the method failed; nothing else is then valid
};

/// The CPU time of one evaluation of each kind, measured on the states of a run (median over
/// the repetitions of a pass over all the rows' states, divided by their number), s: what a
/// method's counts cost, to split its time into rows, right-hand sides, Jacobians and the rest.
struct UnitCosts {
  double row = 0.0;              ///< ClosedLoop::observe without the regressor bounds, as in the runs
  double row_with_bounds = 0.0;  ///< the same with them (legsync run's rows)
  double rhs = 0.0;              ///< ClosedLoop::operator()
  double jacobian = 0.0;         ///< ClosedLoop::linearize (J and df/dt)
};

/// One time series file written from the rows of a run, wall times.
struct FileWriteTimes {
  std::size_t bytes = 0;
  TimeStatistics new_file;   ///< into a folder without the file (the earlier one removed, untimed)
  TimeStatistics replacing;  ///< over the file of the repetition before (its pages freed on the way)
};

/// The time series written from the rows of a run of the scenario as it is (its own integrator).
struct CsvMeasurement {
  std::size_t rows = 0;
  FileWriteTimes csv;         ///< write_timeseries_csv
  FileWriteTimes npy;         ///< write_timeseries_npy
  TimeStatistics format;      ///< format_timeseries_csv alone (in memory), wall time
  TimeStatistics simulation;  ///< legsync::simulate of the scenario with its own integrator, wall time
  std::string integrator;     ///< the scenario's integrator
};

struct ScenarioComparison {
  std::string scenario;  ///< the bench scenario's name
  std::string description;
  std::string reference_description;
  int repetitions = 0;
  std::vector<std::string> baselines;  ///< the ratio columns, in order ("odeint", "bdf")
  std::vector<Measurement> measurements;
  /// The part of every method's wall time that is computing the output rows: ClosedLoop::observe
  /// at each output time, into memory allocated beforehand (median over the repetitions, s), and
  /// how many rows.
  double rows_wall_time_s = 0.0;
  std::size_t rows = 0;
  UnitCosts unit_costs;
  std::optional<CsvMeasurement> csv;
};

/// Runs every method at every tolerance set (fixed-step methods once) on the scenario:
/// one untimed run for the counts and the error, then `repetitions` timed runs, taking the
/// methods in turn within each repetition so that slow drifts of the machine spread evenly.
[[nodiscard]] ScenarioComparison compare_integrators(const BenchScenario& scenario,
                                                     const Reference& reference,
                                                     const std::vector<Method>& methods,
                                                     const ComparisonOptions& options);

/// The comparison as a table, one row per measurement; then where each method's CPU time goes
/// (UnitCosts), the CSV's cost, and issue 4's goal against the measurements.
void print_comparison(std::ostream& out, const ScenarioComparison& comparison);

/// "2 cores (nproc), AMD EPYC ..., GCC 12.2.0": the CPUs this process may run on, the CPU
/// model from /proc/cpuinfo and the compiler.
[[nodiscard]] std::string machine_description();

}  // namespace legsync::bench
