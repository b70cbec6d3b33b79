// Runs the embedded paper scenario through the installed library; exits 0 when the slave
// synchronizes joint 1 within the paper's 0.55-0.62 s.
#include <iostream>
#include <legsync/io/scenario_reader.hpp>
#include <legsync/metrics/sync_metrics.hpp>
#include <legsync/sim/simulate.hpp>

int main() {
  // The whole 15 s: the tolerance is 1 % of the amplitude over the run.
  const legsync::Scenario scenario = legsync::paper_scenario();
  const legsync::SimulationResult result = legsync::simulate(scenario);
  const legsync::RunMetrics metrics = legsync::compute_metrics(result.rows, scenario.sync_tolerance);
  if (!metrics.sync_time[0]) return 1;
  std::cout << "sync time of joint 1: " << *metrics.sync_time[0] << " s\n";
  return *metrics.sync_time[0] >= 0.55 && *metrics.sync_time[0] <= 0.62 ? 0 : 1;
}
