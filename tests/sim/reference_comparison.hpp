// How far a simulation of one of tests/data/reference's scenarios lies from that independent
// simulator's trajectory: the stiff integrators' tests share it.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "legsync/io/csv_table.hpp"
#include "legsync/io/scenario_reader.hpp"
#include "legsync/sim/simulate.hpp"

namespace legsync::test {

/// The largest differences over every row, in the angles (qm, qs; rad) and in the velocities
/// (dqm, dqs; rad/s), and the run's counts.
struct ReferenceComparison {
  double angle = 0.0;
  double velocity = 0.0;
  IntegratorStatistics statistics;
};

/// Simulates reference/<name>.toml with `integrator` at `rtol` and `atol`, and compares it,
/// row by row, with reference/<name>/timeseries.csv (the row counts must agree).
inline ReferenceComparison compare_with_reference(const std::string& name, IntegratorKind integrator,
                                                  double rtol, double atol) {
  Scenario scenario = read_scenario_file(std::string(LEGSYNC_TEST_DATA) + "/reference/" + name + ".toml");
  scenario.simulation.integrator = integrator;
  scenario.simulation.rtol = rtol;
  scenario.simulation.atol = atol;
  const SimulationResult result = simulate(scenario);
  const CsvTable reference =
      read_csv_table(std::string(LEGSYNC_TEST_DATA) + "/reference/" + name + "/timeseries.csv");
  ReferenceComparison comparison;
  comparison.statistics = result.statistics;
  EXPECT_EQ(reference.rows(), result.rows.size()) << name;
  const std::size_t rows = std::min(reference.rows(), result.rows.size());
  const char* names[] = {"qm1", "qm2", "dqm1", "dqm2", "qs1", "qs2", "dqs1", "dqs2"};
  for (std::size_t i = 0; i < rows; ++i) {
    const OutputRow& r = result.rows[i];
    const double ours[] = {r.qm[0], r.qm[1], r.dqm[0], r.dqm[1], r.qs[0], r.qs[1], r.dqs[0], r.dqs[1]};
    for (int k = 0; k < 8; ++k) {
      double& worst = (k % 4) < 2 ? comparison.angle : comparison.velocity;
      worst = std::max(worst, std::abs(ours[k] - reference.column(names[k])[i]));
    }
  }
  return comparison;
}

}  // namespace legsync::test
