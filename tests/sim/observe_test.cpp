// The output rows: the lean row of the paper's configuration (phase, controlled master,
// constant gains) holds exactly what the general evaluation gives.
#include <gtest/gtest.h>

#include <vector>

#include "legsync/io/scenario_reader.hpp"
#include "legsync/sim/closed_loop.hpp"
#include "legsync/sim/simulate.hpp"

namespace legsync {
namespace {

TEST(ClosedLoop, RowsAreTheEvaluationsColumns) {
  const Scenario scenario = paper_scenario();
  const SimulationResult run = simulate(scenario);
  const MasterTrajectory trajectory = make_trajectory(scenario);
  ClosedLoop lean(scenario, trajectory, nullptr), general(scenario, trajectory, nullptr);
  lean.track_regressor_bounds(false);    // the lean row
  general.track_regressor_bounds(true);  // the general one (it also widens the bounds)
  ASSERT_GT(run.rows.size(), 10000u);
  for (std::size_t i = 0; i < run.rows.size(); i += 7) {
    const OutputRow& r = run.rows[i];
    ClosedLoopState x;
    x << r.qm, r.dqm, r.qs, r.dqs;
    const OutputRow a = lean.observe(r.t, x), b = general.observe(r.t, x);
    const auto va = row_values(a), vb = row_values(b);
    for (std::size_t k = 0; k < va.size(); ++k)
      ASSERT_EQ(va[k], vb[k]) << kTimeseriesColumns[k] << " at " << r.t;
    const ClosedLoopEvaluation e = general.evaluate(r.t, x);
    ASSERT_EQ(a.tau_m, e.master.tau);
    ASSERT_EQ(a.tau_s, e.slave.tau);
    ASSERT_EQ(a.es, e.slave.error);
    ASSERT_EQ(a.qrs, e.slave_reference.q);
    // The run's own rows are these.
    ASSERT_EQ(row_values(r), va) << r.t;
  }
}

}  // namespace
}  // namespace legsync
