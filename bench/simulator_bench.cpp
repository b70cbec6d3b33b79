// The simulator's costs under Google Benchmark: one evaluation of the closed loop's right-hand
// side, of its analytic Jacobian and of one output row at states along the paper run, writing the paper
// run's timeseries.csv and timeseries.npy, and a whole run of the paper scenario and of the walking
// scenario (a recorded gait) by every method of the integrator comparison (integrator_comparison.hpp) at the
// scenario's tolerances, with its CPU time, right-hand-side evaluations and steps as counters. `legsync
// bench` is the comparison itself, with the errors against the reference.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "integrator_comparison.hpp"
#include "legsync/io/scenario_reader.hpp"
#include "legsync/io/timeseries_csv.hpp"
#include "legsync/io/timeseries_npy.hpp"
#include "legsync/sim/closed_loop.hpp"
#include "legsync/sim/simulate.hpp"

namespace legsync::bench {
namespace {

/// The paper scenario, its checked path and 1000 states along its run (transient included).
struct PaperFixture {
  Scenario scenario = paper_scenario();
  MasterTrajectory trajectory = make_trajectory(scenario);
  std::vector<double> times;
  std::vector<ClosedLoopState> states;

  PaperFixture() {
    const SimulationResult run = simulate(scenario);
    const std::size_t stride = run.rows.size() / 1000;
    for (std::size_t i = 0; i < run.rows.size(); i += stride) {
      const OutputRow& r = run.rows[i];
      ClosedLoopState x;
      x << r.qm, r.dqm, r.qs, r.dqs;
      times.push_back(r.t);
      states.push_back(x);
    }
  }
};

const PaperFixture& paper() {
  static const PaperFixture fixture;
  return fixture;
}

void closed_loop_rhs(benchmark::State& state) {
  const PaperFixture& f = paper();
  ClosedLoop loop(f.scenario, f.trajectory, nullptr);
  ClosedLoopState dxdt;
  std::size_t i = 0;
  for (auto _ : state) {
    loop(f.times[i], f.states[i], dxdt);
    benchmark::DoNotOptimize(dxdt);
    i = (i + 1) % f.states.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(closed_loop_rhs);

void closed_loop_jacobian(benchmark::State& state) {
  const PaperFixture& f = paper();
  const ClosedLoop loop(f.scenario, f.trajectory, nullptr);
  ClosedLoopJacobian J;
  std::size_t i = 0;
  for (auto _ : state) {
    loop.jacobian(f.times[i], f.states[i], J);
    benchmark::DoNotOptimize(J);
    i = (i + 1) % f.states.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(closed_loop_jacobian);

/// One output row (what every method pays per output time, 15001 times in a paper run).
void closed_loop_observe(benchmark::State& state) {
  const PaperFixture& f = paper();
  ClosedLoop loop(f.scenario, f.trajectory, nullptr);
  std::size_t i = 0;
  for (auto _ : state) {
    OutputRow row = loop.observe(f.times[i], f.states[i]);
    benchmark::DoNotOptimize(row);
    i = (i + 1) % f.states.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(closed_loop_observe);

/// Building the paper scenario's master trajectory (make_trajectory: the path checked in closed
/// form and its table built), which a run does before its clock starts (a sweep's cases that
/// share the path share one).
void paper_trajectory_build(benchmark::State& state) {
  const Scenario scenario = paper_scenario();
  for (auto _ : state) {
    MasterTrajectory trajectory = make_trajectory(scenario);
    benchmark::DoNotOptimize(trajectory);
  }
}
BENCHMARK(paper_trajectory_build)->Unit(benchmark::kMicrosecond);

/// Writing the paper run's 15001 rows (its own dopri5 run) into a new file, as `legsync run` does
/// (it removes an earlier run's results first; the removal is not timed): timeseries.csv
/// (shortest round-trip decimals) and timeseries.npy (the doubles).
using TimeseriesWriter = void (*)(const std::filesystem::path&, std::span<const OutputRow>);
void timeseries_write(benchmark::State& state, TimeseriesWriter write, const char* file_name) {
  static const SimulationResult run = simulate(paper_scenario());
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("legsync-bench-" + std::to_string(::getpid()) + "-" + file_name);
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove(file);
    state.ResumeTiming();
    write(file, run.rows);
  }
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(file));
  state.counters["rows"] = static_cast<double>(run.rows.size());
  std::filesystem::remove(file);
}
BENCHMARK_CAPTURE(timeseries_write, csv, write_timeseries_csv, "timeseries.csv")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(timeseries_write, npy, write_timeseries_npy, "timeseries.npy")
    ->Unit(benchmark::kMillisecond);

/// A bench scenario (bench_scenarios()) and its checked path, loaded once.
struct ScenarioFixture {
  Scenario scenario;
  MasterTrajectory trajectory;
  explicit ScenarioFixture(Scenario s) : scenario(std::move(s)), trajectory(make_trajectory(scenario)) {}
};

const ScenarioFixture& scenario_fixture(const std::string& name) {
  static const std::vector<std::pair<std::string, ScenarioFixture>> fixtures = [] {
    std::vector<std::pair<std::string, ScenarioFixture>> all;
    for (BenchScenario& s : bench_scenarios())
      all.emplace_back(s.name, ScenarioFixture(std::move(s.scenario)));
    return all;
  }();
  for (const auto& [fixture_name, fixture] : fixtures) {
    if (fixture_name == name) return fixture;
  }
  throw std::invalid_argument("no bench scenario " + name);
}

/// A whole run of a scenario (the paper's: 15 s, rows every 1 ms; walking: 3.4 s) by one
/// method at the scenario's tolerances.
void scenario_run(benchmark::State& state, const std::string& scenario_name, const Method& method) {
  const ScenarioFixture& f = scenario_fixture(scenario_name);
  MethodSettings settings;
  if (method.fixed_step) {
    settings.step = *method.fixed_step;
  } else {
    settings.rtol = *f.scenario.simulation.rtol;
    settings.atol = *f.scenario.simulation.atol;
    settings.max_step = f.scenario.simulation.max_step.value_or(0.0);
  }
  MethodRun last;
  for (auto _ : state) {
    last = MethodRun();  // the previous rows freed before the next run, as in `legsync bench`
    last = method.run(f.scenario, f.trajectory, settings);
    // The run's own clock, as `legsync bench` reports it: the closed loop, the solver's
    // set-up, the integration and the rows, not the path check.
    state.SetIterationTime(last.wall_time_s);
    benchmark::DoNotOptimize(last.rows.data());
  }
  state.counters["cpu_ms"] = last.cpu_time_s * 1e3;
  state.counters["rhs_evaluations"] = static_cast<double>(last.rhs_evaluations);
  state.counters["jacobian_evaluations"] = static_cast<double>(last.jacobian_evaluations);
  state.counters["steps"] = static_cast<double>(last.steps);
  state.counters["rejected_steps"] = static_cast<double>(last.rejected_steps);
}

// One benchmark per scenario and comparison method, registered from the lists themselves:
// paper_run/<method> (the paper scenario, in phase) and walking_run/<method> (the recorded gait).
const bool kRegistered = [] {
  static const std::vector<Method> methods = comparison_methods();
  for (const std::string scenario : {"paper", "walking"}) {
    for (const Method& method : methods) {
      std::string name = scenario + "_run/" + method.name;
      if (method.fixed_step) {
        std::ostringstream step;
        step << "/h=" << *method.fixed_step;
        name += step.str();
      }
      for (char& c : name) c = c == ' ' ? '_' : c;
      benchmark::RegisterBenchmark(name.c_str(), scenario_run, scenario, method)
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond);
    }
  }
  return true;
}();

}  // namespace
}  // namespace legsync::bench
