// The paper's section 6 from the embedded scenario: the slave synchronizes joint 1 in about
// 0.59 s (the paper: "in 0.596 s"; we accept [0.55, 0.62]) and joint 2 within 0.25 s; the
// master's desired joints start at [-1.671, 1.666]; and eq. 28 along the run gives back the
// scenario's constant gains (SCENARIO.md's comment says that is how they were made).
#include <gtest/gtest.h>

#include "legsync/io/scenario_reader.hpp"
#include "legsync/io/summary_json.hpp"
#include "legsync/metrics/sync_metrics.hpp"
#include "legsync/sim/closed_loop.hpp"
#include "legsync/sim/simulate.hpp"

namespace legsync {
namespace {

class PaperScenario : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new Scenario(paper_scenario());
    result_ = new SimulationResult(simulate(*scenario_));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete scenario_;
  }
  static Scenario* scenario_;
  static SimulationResult* result_;
};
Scenario* PaperScenario::scenario_ = nullptr;
SimulationResult* PaperScenario::result_ = nullptr;

TEST_F(PaperScenario, SlaveSynchronizesAsReported) {
  const RunMetrics metrics = compute_metrics(result_->rows, scenario_->sync_tolerance);
  ASSERT_TRUE(metrics.sync_time[0].has_value());
  ASSERT_TRUE(metrics.sync_time[1].has_value());
  EXPECT_GE(*metrics.sync_time[0], 0.55);
  EXPECT_LE(*metrics.sync_time[0], 0.62);
  EXPECT_LE(*metrics.sync_time[1], 0.25);
}

TEST_F(PaperScenario, MasterStartsAtThePapersDesiredJoints) {
  const OutputRow& first = result_->rows.front();
  EXPECT_NEAR(first.qd[0], -1.671, 5e-4);
  EXPECT_NEAR(first.qd[1], 1.666, 5e-4);
  // Figure 4: q_m1 starts at -1.571 and q_s1 at -1.471; q2 of both at 1.571.
  EXPECT_NEAR(first.qm[0], -1.571, 5e-4);
  EXPECT_NEAR(first.qs[0], -1.471, 5e-4);
  EXPECT_NEAR(first.qs[1], 1.571, 5e-4);
}

TEST_F(PaperScenario, RowsCoverTheRunAtOutputDt) {
  ASSERT_EQ(result_->rows.size(), 15001u);
  EXPECT_EQ(result_->rows.front().t, 0.0);
  EXPECT_EQ(result_->rows.back().t, 15.0);
  EXPECT_DOUBLE_EQ(result_->rows[7000].t, 7.0);
}

TEST_F(PaperScenario, Eq28AlongTheRunGivesTheScenariosGains) {
  const GainDesign master = design_gains(scenario_->master, result_->master_regressor_bound);
  const GainDesign slave = design_gains(scenario_->slave, result_->slave_regressor_bound);
  // Printed to two decimals in the scenario; the bound depends slightly on the run's rows.
  EXPECT_NEAR(master.k[0], 127.25, 0.05);
  EXPECT_NEAR(master.k[1], 42.67, 0.05);
  EXPECT_NEAR(slave.k[0], 1218.36, 0.5);
  EXPECT_NEAR(slave.k[1], 150.44, 0.5);
}

TEST_F(PaperScenario, TorquesSaturateAtTheGains) {
  const RunMetrics metrics = compute_metrics(result_->rows, scenario_->sync_tolerance);
  EXPECT_DOUBLE_EQ(metrics.max_abs_tau_m[0], 127.25);
  EXPECT_DOUBLE_EQ(metrics.max_abs_tau_s[0], 1218.36);
  EXPECT_LE(metrics.max_abs_tau_s[1], 150.44);
}

TEST(PaperScenarioAntiPhase, ReferenceIsTheInitialPostureUntilTheDelayThenTheDelayedMaster) {
  Scenario scenario = paper_scenario();
  scenario.sync.mode = SyncMode::anti_phase;
  scenario.simulation.duration = 7.0;
  scenario.simulation.output_dt = 0.01;
  const SimulationResult result = simulate(scenario);
  EXPECT_DOUBLE_EQ(result.delay, 5.0);
  for (const OutputRow& row : result.rows) {
    if (row.t < 5.0) {
      EXPECT_EQ(row.qrs, scenario.master.initial_q) << row.t;
    } else {
      // t = 5 + k/100: the master row at t - 5 is row k.
      const auto k = static_cast<std::size_t>(std::lround((row.t - 5.0) * 100.0));
      EXPECT_NEAR((row.qrs - result.rows[k].qm).norm(), 0.0, 1e-6) << row.t;
    }
  }
}

}  // namespace
}  // namespace legsync

namespace legsync {
namespace {

TEST(MasterHistory, KeepsOnlyWhatTheDelayedReferenceCanReach) {
  MasterHistory history;
  DenseStep<8> step;
  step.h = 0.5;
  step.y0.setZero();
  step.r1.setConstant(0.1);
  step.r2.setZero();
  step.r3.setZero();
  step.r4.setZero();
  for (int k = 0; k < 20; ++k, step.t0 += step.h) history.append(step);  // [0, 10]
  EXPECT_EQ(history.size(), 20u);
  history.discard_before(4.2);  // the step [4.0, 4.5] still reaches past 4.2
  EXPECT_EQ(history.size(), 12u);
  EXPECT_NEAR(history.at(4.25)[0], 0.05, 1e-15);
  EXPECT_NEAR(history.at(9.4)[0], 0.08, 1e-15);  // y0 + theta r1 at theta = 0.8
}

}  // namespace
}  // namespace legsync
