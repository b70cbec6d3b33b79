#include "integrator_comparison.hpp"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <span>
#include <sstream>
#include <stdexcept>

#include "external_solvers.hpp"
#include "legsync/io/csv_table.hpp"
#include "legsync/io/scenario_reader.hpp"
#include "legsync/io/timeseries_csv.hpp"
#include "legsync/io/timeseries_npy.hpp"
#include "legsync/sim/closed_loop.hpp"
#include "legsync/sim/run_clock.hpp"
#include "legsync/sim/simulate.hpp"

namespace legsync::bench {

RunFunction legsync_integrator(IntegratorKind kind) {
  return [kind](const Scenario& scenario, const MasterTrajectory&, const MethodSettings& settings) {
    Scenario s = scenario;
    s.simulation.integrator = kind;
    if (settings.step > 0.0) {
      s.simulation.step = settings.step;
      s.simulation.rtol.reset();
      s.simulation.atol.reset();
      s.simulation.max_step.reset();
    } else {
      s.simulation.rtol = settings.rtol;
      s.simulation.atol = settings.atol;
      s.simulation.max_step = settings.max_step;
      s.simulation.step.reset();
    }
    // simulate() checks the scenario and its path before its clock starts, as the other
    // methods get the checked path.
    // The rows of SCENARIO.md's contract, as every method makes them: without the regressor
    // bounds along the run (summary.json's eq. 28 extra; UnitCosts::row_with_bounds prices them).
    SimulationOptions options;
    options.regressor_bounds = false;
    SimulationResult result = simulate(s, options);
    MethodRun run;
    run.rows = std::move(result.rows);
    run.rhs_evaluations = result.statistics.rhs_evaluations;
    run.jacobian_evaluations = result.statistics.jacobian_evaluations;
    run.steps = result.statistics.accepted_steps;
    run.rejected_steps = result.statistics.rejected_steps;
    run.wall_time_s = result.wall_time_s;
    run.cpu_time_s = result.cpu_time_s;
    return run;
  };
}

namespace {

/// The tolerance set of the scenario's own rtol and atol (default_tolerance_sets).
constexpr std::string_view kScenarioToleranceSet = "scenario";

/// RK4's steps, s. The paper scenario's fastest closed-loop eigenvalue is -5920 1/s (`legsync
/// check --along-run`), and RK4's stability interval on the negative real axis gives
/// 2.785 / |lambda| = 4.7e-4 s. Measured on
/// the paper scenario, in phase and anti-phase: up to 4.7e-4 s the error against the reference
/// stays below 4e-6 rad (set by the start's transient); from 5e-4 s on, RK4 settles into a
/// chattering limit cycle inside the boundary layer instead of diverging (the saturation bounds
/// the torque) and the error jumps to 3e-4 rad and 1.6e-2 rad/s (docs/performance.md).
/// 4e-4 s is the cheapest round step inside the limit, 1e-4 s an accurate one.
constexpr double kRk4StepNearLimit = 4e-4;
constexpr double kRk4StepAccurate = 1e-4;

}  // namespace

std::vector<Method> comparison_methods() {
  // One entry per method. A legsync integrator is legsync_integrator(IntegratorKind::...).
  return {
      {"legsync dopri5", legsync_integrator(IntegratorKind::dopri5), std::nullopt, "",
       "legsync::simulate, Dormand-Prince 5(4), ode45's error control: max_i |err_i| / max(rtol "
       "max(|y_i|, |y_new,i|), atol) <= 1"},
      {"legsync rk4", legsync_integrator(IntegratorKind::rk4), kRk4StepNearLimit, "",
       "legsync::simulate, classic RK4 at fixed steps inside its stability limit (between 4.7e-4 and 5e-4 s "
       "here)"},
      {"legsync rk4", legsync_integrator(IntegratorKind::rk4), kRk4StepAccurate, "", ""},
      {"legsync rosenbrock23", legsync_integrator(IntegratorKind::rosenbrock23), std::nullopt, "",
       "legsync::simulate, L-stable Rosenbrock 2(3) (ode23s's formula) with ClosedLoop's analytic "
       "linearization, ode45's error norm"},
      {"legsync rodas4", legsync_integrator(IntegratorKind::rodas4), std::nullopt, "",
       "legsync::simulate, L-stable Rosenbrock 4(3) (Hairer-Wanner's RODAS) with ClosedLoop's analytic "
       "linearization, ode45's error norm"},
      {"legsync rodas3", legsync_integrator(IntegratorKind::rodas3), std::nullopt, "",
       "legsync::simulate, L-stable Rosenbrock 3(2) (Sandu et al.'s RODAS3, three evaluations a step) with "
       "ClosedLoop's analytic linearization, ode45's error norm"},
      {"odeint dopri5", run_odeint_dopri5, std::nullopt, "odeint",
       "make_dense_output(atol, rtol, max_step, runge_kutta_dopri5<std::array<double, 8>>()); error "
       "max_i |err_i| / (atol + rtol (|y_i| + h |dy_i/dt|)) <= 1"},
      {"cvode adams",
       [](const Scenario& s, const MasterTrajectory& p, const MethodSettings& m) {
         return run_cvode(CvodeMethod::adams, s, p, m);
       },
       std::nullopt, "",
       "CVODE Adams-Moulton (orders 1-12), fixed-point iteration; error in the weighted RMS norm, "
       "weights 1 / (rtol |y_i| + atol)"},
      {"cvode bdf",
       [](const Scenario& s, const MasterTrajectory& p, const MethodSettings& m) {
         return run_cvode(CvodeMethod::bdf, s, p, m);
       },
       std::nullopt, "bdf", "CVODE BDF (orders 1-5), Newton, dense LU, ClosedLoop::jacobian"},
      {"cvode bdf dq-jac",
       [](const Scenario& s, const MasterTrajectory& p, const MethodSettings& m) {
         return run_cvode(CvodeMethod::bdf_dq_jacobian, s, p, m);
       },
       std::nullopt, "",
       "CVODE BDF, Newton, dense LU, CVODE's difference-quotient Jacobian (8 evaluations each)"},
  };
}

std::vector<BenchScenario> bench_scenarios() {
  const auto anti_phase = [](Scenario s, double duration) {
    s.name += "-antiphase";
    s.sync.mode = SyncMode::anti_phase;
    s.simulation.duration = duration;
    return s;
  };
  // One entry per scenario: its name, the scenario, and its reference's folder (empty:
  // computed). A scenario file is read from the source tree's scenarios/.
  return {
      {"paper", paper_scenario(), "paper-tight"},
      {"paper-antiphase", anti_phase(paper_scenario(), 12.0), "paper-antiphase"},
      {"walking", read_scenario_file(default_scenario_dir() / "walking.toml"), ""},
  };
}

std::vector<std::string> bench_scenario_names() { return {"paper", "paper-antiphase", "walking"}; }

std::filesystem::path default_reference_dir() { return LEGSYNC_BENCH_REFERENCE_DIR; }
std::filesystem::path default_scenario_dir() { return LEGSYNC_BENCH_SCENARIO_DIR; }

Reference read_reference(const std::filesystem::path& timeseries_csv) {
  const CsvTable table = read_csv_table(timeseries_csv);
  Reference reference;
  reference.file = timeseries_csv;
  reference.t = table.column("t");
  constexpr const char* kColumns[8] = {"qm1", "qm2", "dqm1", "dqm2", "qs1", "qs2", "dqs1", "dqs2"};
  reference.x.resize(table.rows());
  for (int c = 0; c < 8; ++c) {
    const std::vector<double>& column = table.column(kColumns[c]);
    for (std::size_t i = 0; i < column.size(); ++i) reference.x[i][static_cast<std::size_t>(c)] = column[i];
  }
  return reference;
}

ErrorSummary compare_with_reference(std::span<const OutputRow> rows, double output_dt,
                                    const Reference& reference) {
  ErrorSummary error;
  for (std::size_t i = 0; i < reference.t.size(); ++i) {
    const double t = reference.t[i];
    const auto row = static_cast<std::size_t>(std::llround(t / output_dt));
    if (row >= rows.size() || std::abs(rows[row].t - t) > 1e-9) {
      throw std::invalid_argument("the reference's time " + std::to_string(t) +
                                  " s is not one of the run's output times");
    }
    const OutputRow& r = rows[row];
    const std::array<double, 8>& x = reference.x[i];
    const double angle = std::max({std::abs(r.qm[0] - x[0]), std::abs(r.qm[1] - x[1]),
                                   std::abs(r.qs[0] - x[4]), std::abs(r.qs[1] - x[5])});
    const double velocity = std::max({std::abs(r.dqm[0] - x[2]), std::abs(r.dqm[1] - x[3]),
                                      std::abs(r.dqs[0] - x[6]), std::abs(r.dqs[1] - x[7])});
    // A NaN counts as the worst error.
    if (!(angle <= error.angle)) {
      error.angle = std::isnan(angle) ? INFINITY : angle;
      error.angle_time = t;
    }
    if (!(velocity <= error.velocity)) {
      error.velocity = std::isnan(velocity) ? INFINITY : velocity;
      error.velocity_time = t;
    }
  }
  return error;
}

std::vector<ToleranceSet> default_tolerance_sets() {
  return {{std::string(kScenarioToleranceSet), 0.0, 0.0}, {"tight", 1e-8, 1e-10}};
}

namespace {

/// `precision` significant digits; small and large values as 4e-4 or 2.5e-4, not 0.00025.
std::string format_number(double value, int precision = 3) {
  std::ostringstream out;
  if (value != 0.0 && std::isfinite(value) && (std::abs(value) < 1e-2 || std::abs(value) >= 1e5)) {
    int exponent = static_cast<int>(std::floor(std::log10(std::abs(value))));
    const double scale = std::pow(10.0, precision - 1);
    double mantissa = std::round(value / std::pow(10.0, exponent) * scale) / scale;
    if (std::abs(mantissa) >= 10.0) {
      mantissa /= 10.0;
      ++exponent;
    }
    out << std::setprecision(precision) << mantissa << "e" << exponent;
  } else {
    out << std::setprecision(precision) << value;
  }
  return out.str();
}

/// Milliseconds with 3 significant digits at most 1 decimal beyond them: 5.13, 27.8, 114.8.
std::string format_ms(double seconds) {
  std::ostringstream out;
  const double ms = seconds * 1e3;
  out << std::fixed << std::setprecision(ms < 10.0 ? 2 : 1) << ms;
  return out.str();
}

std::string format_ratio(double ratio) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(ratio < 10.0 ? 2 : 1) << ratio;
  return out.str();
}

/// The q-quantile of sorted values, linearly interpolated.
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double position = q * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + fraction * (sorted[above] - sorted[below]);
}

struct Job {
  const Method* method;
  Measurement measurement;
};

/// A run's rows as (t, x) for re-evaluating them.
using RowStates = std::vector<std::pair<double, ClosedLoopState>>;

/// The master's past as the rows' master states joined by straight lines, so that in
/// anti-phase the lookup and the delayed master's dynamics cost what they cost in a run.
MasterHistory history_through(const RowStates& states) {
  MasterHistory history;
  for (std::size_t i = 0; i + 1 < states.size(); ++i) {
    DenseStep<8> step;
    step.t0 = states[i].first;
    step.h = states[i + 1].first - states[i].first;
    step.y0 = states[i].second;
    step.r1 = states[i + 1].second - states[i].second;
    step.r2.setZero();
    step.r3.setZero();
    step.r4.setZero();
    history.append(step);
  }
  return history;
}

/// The median wall time of the output rows' computation alone: ClosedLoop::observe at each
/// row's time and state, into memory allocated (and touched) beforehand; and the CPU time
/// per evaluation of a row, a right-hand side and a linearization at the same states.
void time_rows(const Scenario& scenario, const MasterTrajectory& trajectory, const RowStates& states,
               int repetitions, ScenarioComparison& comparison) {
  const MasterHistory history = history_through(states);
  OutputRows rows(states.size());
  std::vector<double> wall, row_cpu, row_with_bounds_cpu, rhs_cpu, jacobian_cpu;
  const double n = static_cast<double>(states.size());
  ClosedLoopState sink = ClosedLoopState::Zero();
  for (int r = 0; r < repetitions; ++r) {
    rows.clear();
    {
      const RunClock clock;
      ClosedLoop loop(scenario, trajectory, &history);
      loop.track_regressor_bounds(false);  // as in the runs (RowRecorder)
      for (const auto& [t, x] : states) rows.push_back(loop.observe(t, x));
      wall.push_back(clock.wall_s());
      row_cpu.push_back(clock.cpu_s() / n);
    }
    {
      rows.clear();
      const RunClock clock;
      ClosedLoop loop(scenario, trajectory, &history);
      for (const auto& [t, x] : states) rows.push_back(loop.observe(t, x));
      row_with_bounds_cpu.push_back(clock.cpu_s() / n);
    }
    ClosedLoop loop(scenario, trajectory, &history);
    {
      const RunClock clock;
      ClosedLoopState dxdt;
      for (const auto& [t, x] : states) {
        loop(t, x, dxdt);
        sink += dxdt;
      }
      rhs_cpu.push_back(clock.cpu_s() / n);
    }
    {
      const RunClock clock;
      ClosedLoopJacobian J;
      ClosedLoopState T;
      for (const auto& [t, x] : states) {
        loop.linearize(t, x, J, T);
        sink += T + J.col(0);
      }
      jacobian_cpu.push_back(clock.cpu_s() / n);
    }
  }
  if (!sink.allFinite()) throw std::runtime_error("the unit costs' evaluations were not finite");
  comparison.rows = states.size();
  comparison.rows_wall_time_s = time_statistics(wall).median;
  comparison.unit_costs.row = time_statistics(row_cpu).median;
  comparison.unit_costs.row_with_bounds = time_statistics(row_with_bounds_cpu).median;
  comparison.unit_costs.rhs = time_statistics(rhs_cpu).median;
  comparison.unit_costs.jacobian = time_statistics(jacobian_cpu).median;
}

/// The time series files of a run of the scenario as it is (its own integrator and
/// tolerances): the CSV's formatting alone, and each file written into a new file and over the
/// one before (a temporary folder, removed after), each `repetitions` times, against the run's
/// own wall time.
CsvMeasurement measure_csv(const Scenario& scenario, int repetitions) {
  CsvMeasurement csv;
  csv.integrator = std::string(to_string(scenario.simulation.integrator));
  std::vector<double> simulation, format;
  std::vector<double> csv_new, csv_replacing, npy_new, npy_replacing;
  SimulationResult result;
  for (int r = 0; r < repetitions; ++r) {
    result = simulate(scenario);
    simulation.push_back(result.wall_time_s);
  }
  csv.rows = result.rows.size();
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("legsync-bench-csv-" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  const auto time_write = [&](const std::filesystem::path& file, auto write, std::vector<double>& new_file,
                              std::vector<double>& replacing) {
    std::filesystem::remove(file);
    RunClock clock;
    write(file, result.rows);
    new_file.push_back(clock.wall_s());
    clock = RunClock();
    write(file, result.rows);
    replacing.push_back(clock.wall_s());
    return std::filesystem::file_size(file);
  };
  try {
    for (int r = 0; r < repetitions; ++r) {
      {
        const RunClock clock;
        const std::string text = format_timeseries_csv(result.rows);
        format.push_back(clock.wall_s());
      }
      csv.csv.bytes = time_write(folder / "timeseries.csv", write_timeseries_csv, csv_new, csv_replacing);
      csv.npy.bytes = time_write(folder / "timeseries.npy", write_timeseries_npy, npy_new, npy_replacing);
    }
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove_all(folder, ignored);
    throw;
  }
  std::error_code ignored;
  std::filesystem::remove_all(folder, ignored);
  csv.simulation = time_statistics(simulation);
  csv.format = time_statistics(format);
  csv.csv.new_file = time_statistics(csv_new);
  csv.csv.replacing = time_statistics(csv_replacing);
  csv.npy.new_file = time_statistics(npy_new);
  csv.npy.replacing = time_statistics(npy_replacing);
  return csv;
}

}  // namespace

TimeStatistics time_statistics(std::vector<double> times_s) {
  TimeStatistics statistics;
  if (times_s.empty()) return statistics;
  std::sort(times_s.begin(), times_s.end());
  statistics.median = quantile(times_s, 0.5);
  statistics.first_quartile = quantile(times_s, 0.25);
  statistics.third_quartile = quantile(times_s, 0.75);
  return statistics;
}

Reference compute_reference(const BenchScenario& bench) {
  Scenario scenario = bench.scenario;
  const MasterTrajectory trajectory = make_trajectory(scenario);
  MethodSettings settings;
  settings.rtol = 1e-12;
  settings.atol = 1e-14;
  settings.max_step = scenario.simulation.max_step.value_or(0.0);
  const MethodRun run = run_odeint_dopri5(scenario, trajectory, settings);
  Reference reference;
  reference.description = "computed: odeint dopri5 at rtol 1e-12, atol 1e-14";
  constexpr std::size_t kStride = 10;
  for (std::size_t i = 0; i < run.rows.size(); i += kStride) {
    const OutputRow& r = run.rows[i];
    reference.t.push_back(r.t);
    reference.x.push_back({r.qm[0], r.qm[1], r.dqm[0], r.dqm[1], r.qs[0], r.qs[1], r.dqs[0], r.dqs[1]});
  }
  return reference;
}

ScenarioComparison compare_integrators(const BenchScenario& bench, const Reference& reference,
                                       const std::vector<Method>& methods, const ComparisonOptions& options) {
  const Scenario& scenario = bench.scenario;
  (void)validate_settings(scenario);
  const MasterTrajectory trajectory = make_trajectory(scenario);
  const auto progress = [&](const std::string& message) {
    if (options.progress) options.progress(message);
  };

  ScenarioComparison comparison;
  comparison.scenario = bench.name;
  comparison.repetitions = options.repetitions;
  for (const Method& method : methods) {
    if (!method.baseline.empty()) comparison.baselines.push_back(method.baseline);
  }
  {
    std::ostringstream d;
    d << scenario.name << ", " << to_string(scenario.sync.mode);
    if (scenario.sync.mode == SyncMode::anti_phase) d << " (delay " << scenario.delay() << " s)";
    if (scenario.master_mode == MasterMode::driven) d << ", driven master (recorded)";
    d << ", " << scenario.simulation.duration << " s, rows every " << scenario.simulation.output_dt * 1e3
      << " ms";
    if (scenario.simulation.max_step) d << ", max step " << *scenario.simulation.max_step << " s";
    comparison.description = d.str();
    std::ostringstream r;
    r << (bench.reference.empty() ? reference.description : bench.reference) << " (" << reference.t.size()
      << " rows";
    if (reference.t.size() > 1) r << ", every " << (reference.t[1] - reference.t[0]) * 1e3 << " ms";
    r << ")";
    comparison.reference_description = r.str();
  }

  // The jobs: every adaptive method at every tolerance set, the fixed-step ones once.
  std::vector<Job> jobs;
  for (std::size_t set = 0; set < options.tolerance_sets.size(); ++set) {
    const ToleranceSet& tolerances = options.tolerance_sets[set];
    for (const Method& method : methods) {
      if (method.fixed_step && set > 0) continue;
      Measurement m;
      m.method = method.name;
      m.baseline = method.baseline;
      if (method.fixed_step) {
        m.tolerance_set = "fixed step";
        m.method_settings.step = *method.fixed_step;
        m.settings = "h = " + format_number(*method.fixed_step) + " s";
      } else {
        m.tolerance_set = tolerances.name;
        m.method_settings.rtol =
            tolerances.rtol > 0.0 ? tolerances.rtol : scenario.simulation.rtol.value_or(1e-3);
        m.method_settings.atol =
            tolerances.atol > 0.0 ? tolerances.atol : scenario.simulation.atol.value_or(1e-6);
        m.method_settings.max_step = scenario.simulation.max_step.value_or(0.0);
        m.settings = "rtol " + format_number(m.method_settings.rtol) + ", atol " +
                     format_number(m.method_settings.atol);
      }
      jobs.push_back({&method, std::move(m)});
    }
  }

  // One untimed run each: the counts, the error, and a warm cache.
  RowStates row_states;  // of the first run, to time the rows
  for (Job& job : jobs) {
    Measurement& m = job.measurement;
    progress(bench.name + ": " + m.method + " (" + m.settings + "): first run");
    try {
      const MethodRun run = job.method->run(scenario, trajectory, m.method_settings);
      m.rhs_evaluations = run.rhs_evaluations;
      m.jacobian_evaluations = run.jacobian_evaluations;
      m.steps = run.steps;
      m.rejected_steps = run.rejected_steps;
      m.error = compare_with_reference(run.rows, scenario.simulation.output_dt, reference);
      if (row_states.empty()) {
        for (const OutputRow& r : run.rows) {
          ClosedLoopState x;
          x << r.qm, r.dqm, r.qs, r.dqs;
          row_states.emplace_back(r.t, x);
        }
      }
    } catch (const std::exception& error) {
      m.failure = error.what();
      progress(bench.name + ": " + m.method + " failed: " + m.failure);
    }
  }
  // The timed runs, the methods in turn.
  for (int repetition = 1; repetition <= options.repetitions; ++repetition) {
    progress(bench.name + ": repetition " + std::to_string(repetition) + " of " +
             std::to_string(options.repetitions));
    for (Job& job : jobs) {
      Measurement& m = job.measurement;
      if (!m.failure.empty()) continue;
      try {
        const MethodRun run = job.method->run(scenario, trajectory, m.method_settings);
        m.wall_times_s.push_back(run.wall_time_s);
        m.cpu_times_s.push_back(run.cpu_time_s);
      } catch (const std::exception& error) {
        m.failure = error.what();
      }
    }
  }
  for (Job& job : jobs) {
    job.measurement.wall = time_statistics(job.measurement.wall_times_s);
    job.measurement.cpu = time_statistics(job.measurement.cpu_times_s);
  }
  if (!row_states.empty()) {
    progress(bench.name + ": the rows' and evaluations' costs");
    time_rows(scenario, trajectory, row_states, options.repetitions, comparison);
  }
  if (options.csv) {
    progress(bench.name + ": the CSV");
    comparison.csv = measure_csv(scenario, options.repetitions);
  }

  // Ratios against each baseline at the same tolerances; fixed-step methods against the first set's.
  const auto baseline_time = [&](const std::string& baseline, const std::string& set,
                                 bool cpu) -> std::optional<double> {
    for (const Job& job : jobs) {
      const Measurement& m = job.measurement;
      const double time = cpu ? m.cpu.median : m.wall.median;
      if (m.baseline == baseline && m.tolerance_set == set && m.failure.empty() && time > 0.0) return time;
    }
    return std::nullopt;
  };
  for (Job& job : jobs) {
    Measurement& m = job.measurement;
    const std::string set = m.tolerance_set == "fixed step" && !options.tolerance_sets.empty()
                                ? options.tolerance_sets.front().name
                                : m.tolerance_set;
    for (const std::string& baseline : comparison.baselines) {
      const std::optional<double> wall = baseline_time(baseline, set, false);
      const std::optional<double> cpu = baseline_time(baseline, set, true);
      const bool valid = m.failure.empty() && m.wall.median > 0.0 && m.cpu.median > 0.0;
      m.wall_ratio.push_back(wall && valid ? std::optional<double>(*wall / m.wall.median) : std::nullopt);
      m.cpu_ratio.push_back(cpu && valid ? std::optional<double>(*cpu / m.cpu.median) : std::nullopt);
    }
  }
  for (Job& job : jobs) comparison.measurements.push_back(std::move(job.measurement));
  return comparison;
}

namespace {

std::string pad(const std::string& s, std::size_t width, bool left) {
  if (s.size() >= width) return s;
  return left ? s + std::string(width - s.size(), ' ') : std::string(width - s.size(), ' ') + s;
}

void print_table(std::ostream& out, const std::vector<std::pair<std::string, std::size_t>>& header,
                 const std::vector<std::vector<std::string>>& rows) {
  out << " ";
  for (std::size_t i = 0; i < header.size(); ++i) out << " " << pad(header[i].first, header[i].second, i < 2);
  out << "\n";
  for (const std::vector<std::string>& cells : rows) {
    out << " ";
    for (std::size_t i = 0; i < cells.size(); ++i) out << " " << pad(cells[i], header[i].second, i < 2);
    out << "\n";
  }
}

/// The measurement of `method` at `set`, if it ran.
const Measurement* find_measurement(const ScenarioComparison& comparison, const std::string& baseline,
                                    const std::string& set) {
  for (const Measurement& m : comparison.measurements) {
    if (m.baseline == baseline && m.tolerance_set == set && m.failure.empty()) return &m;
  }
  return nullptr;
}

/// Issue 4's goal: at equal or better error (angle and velocity) than the baseline at the
/// same tolerances, at least `factor` times faster.
struct Goal {
  std::string baseline;
  double factor;
};
constexpr double kGoalOdeint = 10.0;
constexpr double kGoalBdf = 2.0;

void print_goal(std::ostream& out, const ScenarioComparison& comparison) {
  const std::vector<Goal> goals = {{"odeint", kGoalOdeint}, {"bdf", kGoalBdf}};
  out << "  issue 4's goal: " << kGoalOdeint << "x odeint dopri5 and " << kGoalBdf
      << "x cvode bdf at the same tolerances, with an error (q and dq) no larger than theirs:\n";
  for (const Measurement& m : comparison.measurements) {
    if (m.method.rfind("legsync", 0) != 0 || m.tolerance_set == "fixed step" || !m.failure.empty()) continue;
    out << "    " << pad(m.method, 20, true) << " " << pad(m.settings, 22, true) << " ";
    bool all_met = true;
    for (std::size_t b = 0; b < comparison.baselines.size(); ++b) {
      const std::string& baseline = comparison.baselines[b];
      const auto goal =
          std::find_if(goals.begin(), goals.end(), [&](const Goal& g) { return g.baseline == baseline; });
      if (goal == goals.end()) continue;
      const Measurement* base = find_measurement(comparison, baseline, m.tolerance_set);
      if (base == nullptr || !m.wall_ratio[b] || !m.cpu_ratio[b]) {
        out << " " << baseline << ": -;";
        all_met = false;
        continue;
      }
      const bool accurate = m.error.angle <= base->error.angle && m.error.velocity <= base->error.velocity;
      const bool fast_wall = *m.wall_ratio[b] >= goal->factor;
      const bool fast_cpu = *m.cpu_ratio[b] >= goal->factor;
      all_met &= accurate && fast_wall && fast_cpu;
      out << " " << baseline << ": " << format_ratio(*m.wall_ratio[b]) << "x wall, "
          << format_ratio(*m.cpu_ratio[b]) << "x cpu, error " << (accurate ? "no larger" : "LARGER") << ";";
    }
    out << (all_met ? " met\n" : " not met\n");
  }
}

}  // namespace

void print_comparison(std::ostream& out, const ScenarioComparison& comparison) {
  out << comparison.scenario << ": " << comparison.description << "\n";
  out << "  error: max over qm, qs (rad) and dqm, dqs (rad/s) against " << comparison.reference_description
      << "; times: median of " << comparison.repetitions << (comparison.repetitions == 1 ? " run" : " runs")
      << " (spread: interquartile range / median of the cpu times)\n";
  if (comparison.rows > 0) {
    out << "  of every wall time, " << std::fixed << std::setprecision(1) << comparison.rows_wall_time_s * 1e3
        << std::defaultfloat << " ms are computing the " << comparison.rows
        << " output rows (ClosedLoop::observe at each output time), whichever the method\n";
  }
  std::vector<std::pair<std::string, std::size_t>> header = {
      {"method", 20}, {"settings", 22}, {"wall ms", 8}, {"cpu ms", 8}, {"spread", 7}};
  for (const std::string& baseline : comparison.baselines) header.emplace_back("x " + baseline, 9);
  for (const std::string& baseline : comparison.baselines) header.emplace_back("cpu x " + baseline, 13);
  for (const auto& column : std::vector<std::pair<std::string, std::size_t>>{{"rhs evals", 10},
                                                                             {"jac evals", 10},
                                                                             {"steps", 8},
                                                                             {"rejected", 9},
                                                                             {"err q rad", 10},
                                                                             {"err dq rad/s", 13}}) {
    header.push_back(column);
  }
  std::vector<std::vector<std::string>> rows;
  for (const Measurement& m : comparison.measurements) {
    std::vector<std::string> cells = {m.method, m.settings};
    if (!m.failure.empty()) {
      cells.push_back("FAILED: " + m.failure);
      rows.push_back(cells);
      continue;
    }
    cells.push_back(format_ms(m.wall.median));
    cells.push_back(format_ms(m.cpu.median));
    cells.push_back(std::to_string(static_cast<int>(std::lround(100.0 * m.cpu.spread()))) + " %");
    for (const auto* ratios : {&m.wall_ratio, &m.cpu_ratio}) {
      for (std::size_t b = 0; b < comparison.baselines.size(); ++b) {
        if (m.baseline == comparison.baselines[b]) {
          cells.emplace_back("1 (base)");
        } else {
          cells.push_back((*ratios)[b] ? format_ratio(*(*ratios)[b]) : "-");
        }
      }
    }
    cells.push_back(std::to_string(m.rhs_evaluations));
    cells.push_back(m.jacobian_evaluations > 0 ? std::to_string(m.jacobian_evaluations) : "-");
    cells.push_back(std::to_string(m.steps));
    cells.push_back(std::to_string(m.rejected_steps));
    cells.push_back(format_number(m.error.angle, 2));
    cells.push_back(format_number(m.error.velocity, 2));
    rows.push_back(cells);
  }
  print_table(out, header, rows);

  if (comparison.rows > 0) {
    const UnitCosts& unit = comparison.unit_costs;
    out << "\n  where the cpu time goes (ms): the counts times the cpu time of one evaluation on the run's "
           "states"
        << " (row " << std::setprecision(3) << unit.row * 1e9 << " ns, " << unit.row_with_bounds * 1e9
        << " ns with the regressor bounds of `legsync run`; rhs " << unit.rhs * 1e9 << " ns; linearization "
        << unit.jacobian * 1e9 << " ns, its own evaluation included)" << std::defaultfloat
        << "; the rest is the solver's own work\n";
    const std::vector<std::pair<std::string, std::size_t>> split_header = {
        {"method", 20}, {"settings", 22}, {"cpu ms", 8}, {"rows", 8},
        {"rhs", 8},     {"jacobian", 9},  {"rest", 8}};
    std::vector<std::vector<std::string>> split;
    for (const Measurement& m : comparison.measurements) {
      if (!m.failure.empty()) continue;
      const double rows_s = unit.row * static_cast<double>(comparison.rows);
      const double rhs_s = unit.rhs * static_cast<double>(m.rhs_evaluations);
      const double jacobian_s = unit.jacobian * static_cast<double>(m.jacobian_evaluations);
      split.push_back({m.method, m.settings, format_ms(m.cpu.median), format_ms(rows_s), format_ms(rhs_s),
                       format_ms(jacobian_s), format_ms(m.cpu.median - rows_s - rhs_s - jacobian_s)});
    }
    print_table(out, split_header, split);
  }
  if (comparison.csv) {
    const CsvMeasurement& csv = *comparison.csv;
    const double simulation = csv.simulation.median;
    // The fastest run of the comparison at the scenario's own tolerances, for the second ratio.
    const Measurement* fastest = nullptr;
    for (const Measurement& m : comparison.measurements) {
      if (m.failure.empty() && m.tolerance_set == kScenarioToleranceSet &&
          (fastest == nullptr || m.wall.median < fastest->wall.median)) {
        fastest = &m;
      }
    }
    const std::string fastest_name = fastest != nullptr ? fastest->method : std::string("-");
    const double fastest_s = fastest != nullptr ? fastest->wall.median : 0.0;
    out << "\n  the time series of the scenario's own run (" << csv.integrator << ", "
        << format_ms(simulation) << " ms wall; the fastest run above: " << fastest_name << ", "
        << format_ms(fastest_s) << " ms) for " << csv.rows
        << " rows,\n  written into a new file (as `legsync run` does: it removes an earlier run's results "
        << "first) and over the file before; x = the run's wall time / the write's (> 1: the write is "
        << "faster);\n  the CSV's formatting alone (in memory) " << format_ms(csv.format.median) << " ms\n";
    // clang-format off
    const std::vector<std::pair<std::string, std::size_t>> file_header = {
        {"file", 15}, {"MB", 5}, {"new ms", 7}, {"x " + csv.integrator, 10}, {"x fastest", 10},
        {"replacing ms", 13}, {"x " + csv.integrator, 10}, {"x fastest", 10}};
    // clang-format on
    std::vector<std::vector<std::string>> file_rows;
    for (const auto& [name, file] :
         {std::pair{"timeseries.csv", &csv.csv}, std::pair{"timeseries.npy", &csv.npy}}) {
      std::ostringstream megabytes;
      megabytes << std::fixed << std::setprecision(2) << static_cast<double>(file->bytes) / 1e6;
      const auto ratio = [](double run_s, double write_s) {
        return run_s > 0.0 ? format_ratio(run_s / write_s) : std::string("-");
      };
      file_rows.push_back({name, megabytes.str(), format_ms(file->new_file.median),
                           ratio(simulation, file->new_file.median), ratio(fastest_s, file->new_file.median),
                           format_ms(file->replacing.median), ratio(simulation, file->replacing.median),
                           ratio(fastest_s, file->replacing.median)});
    }
    print_table(out, file_header, file_rows);
  }
  out << "\n";
  print_goal(out, comparison);
}

std::string machine_description() {
  std::ostringstream out;
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  const int count = sched_getaffinity(0, sizeof(cpus), &cpus) == 0 ? CPU_COUNT(&cpus) : 0;
  out << count << (count == 1 ? " core" : " cores") << " (nproc)";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) out << ", " << line.substr(line.find_first_not_of(" \t", colon + 1));
      break;
    }
  }
#if defined(__clang__)
  out << ", clang " << __clang_major__ << "." << __clang_minor__ << "." << __clang_patchlevel__;
#elif defined(__GNUC__)
  out << ", GCC " << __GNUC__ << "." << __GNUC_MINOR__ << "." << __GNUC_PATCHLEVEL__;
#endif
#ifdef LEGSYNC_BENCH_BUILD_TYPE
  out << " (" << LEGSYNC_BENCH_BUILD_TYPE << ")";
#endif
  return out.str();
}

}  // namespace legsync::bench
