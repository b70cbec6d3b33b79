// simulate() builds the master's trajectory once per thread for runs that share it (a sweep's
// cases): a run follows its own path whatever ran before, and a run after another path is bit
// for bit the run after the same path.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "../common/legs.hpp"
#include "legsync/io/scenario_reader.hpp"
#include "legsync/model/kinematics.hpp"
#include "legsync/sim/simulate.hpp"

namespace legsync {
namespace {

/// A short, coarse paper run (rows every 10 ms for 2 s), fast enough for many.
Scenario short_paper() {
  Scenario scenario = paper_scenario();
  scenario.simulation.duration = 2.0;
  scenario.simulation.output_dt = 0.01;
  scenario.simulation.integrator = IntegratorKind::rodas3;
  return scenario;
}

/// The rows' desired foot against the scenario's own circle, and their desired joints against
/// it through the master's forward kinematics (m); infinite if a row's knee is on the other
/// branch.
double desired_path_error(const Scenario& scenario, const SimulationResult& run) {
  const CirclePath& path = *circle_path(scenario);
  double error = 0.0;
  for (const OutputRow& row : run.rows) {
    Vector2 x, dx, ddx;
    path.foot(row.t, x, dx, ddx);
    error = std::max(error, (row.foot_d - x).norm());
    error = std::max(error, (forward_kinematics(scenario.master.leg, row.qd) - x).norm());
    if (!(path.knee * row.qd[1] > 0.0)) error = std::numeric_limits<double>::infinity();
  }
  return error;
}

TEST(SharedTrajectory, EachRunFollowsItsOwnPathWhicheverRanBefore) {
  // Every quantity the trajectory is made of, changed in turn after a run of the paper.
  const std::vector<std::pair<std::string, std::function<void(Scenario&)>>> changes = {
      {"center", [](Scenario& s) { std::get<CirclePath>(s.trajectory).center[0] += 0.05; }},
      {"radius", [](Scenario& s) { std::get<CirclePath>(s.trajectory).radius = 0.3; }},
      {"omega", [](Scenario& s) { std::get<CirclePath>(s.trajectory).omega *= 1.5; }},
      {"phase", [](Scenario& s) { std::get<CirclePath>(s.trajectory).phase += 0.3; }},
      {"knee", [](Scenario& s) { std::get<CirclePath>(s.trajectory).knee = -1; }},
      {"thigh length",
       [](Scenario& s) {
         PhysicalLegParameters leg = test::paper_master();
         leg.l1 = 1.05;
         s.master.leg = LegModel::from_physical(leg);
       }},
      {"shank length",
       [](Scenario& s) {
         PhysicalLegParameters leg = test::paper_master();
         leg.l2 = 0.95;
         s.master.leg = LegModel::from_physical(leg);
       }},
      {"duration", [](Scenario& s) { s.simulation.duration = 2.5; }},
  };
  const Scenario paper = short_paper();
  const SimulationResult first = simulate(paper);
  EXPECT_LT(desired_path_error(paper, first), 1e-9);
  for (const auto& [name, change] : changes) {
    SCOPED_TRACE(name);
    Scenario changed = paper;
    change(changed);
    (void)simulate(paper);  // the paper's trajectory is the thread's last
    const SimulationResult run = simulate(changed);
    EXPECT_LT(desired_path_error(changed, run), 1e-9);
    EXPECT_NEAR(run.rows.back().t, changed.simulation.duration, 1e-12);
  }
  // And the paper again, after another path: the same rows, bit for bit.
  const SimulationResult again = simulate(paper);
  ASSERT_EQ(again.rows.size(), first.rows.size());
  for (std::size_t i = 0; i < first.rows.size(); ++i) {
    ASSERT_EQ(row_values(again.rows[i]), row_values(first.rows[i])) << "row " << i;
  }
}

TEST(SharedTrajectory, ALongerRunIsCheckedOverItsWholeDuration) {
  // Center (1, -1), radius 0.8, phase 0 leaves the reach at t = 2.28 s: a 2 s run of it is
  // accepted, the same path over 2.5 s is not.
  Scenario scenario = short_paper();
  CirclePath& path = std::get<CirclePath>(scenario.trajectory);
  path.center = {1.0, -1.0};
  path.radius = 0.8;
  path.phase = 0.0;
  EXPECT_NO_THROW((void)simulate(scenario));
  scenario.simulation.duration = 2.5;
  EXPECT_THROW((void)simulate(scenario), ScenarioError);
}

TEST(SharedTrajectory, ARefusedPathLeavesTheLastTrajectoryUsable) {
  const Scenario paper = short_paper();
  const SimulationResult first = simulate(paper);
  Scenario unreachable = paper;
  std::get<CirclePath>(unreachable.trajectory).radius = 2.0;
  EXPECT_THROW((void)simulate(unreachable), ScenarioError);
  const SimulationResult again = simulate(paper);
  ASSERT_EQ(again.rows.size(), first.rows.size());
  EXPECT_EQ(row_values(again.rows.back()), row_values(first.rows.back()));
}

}  // namespace
}  // namespace legsync
