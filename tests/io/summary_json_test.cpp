// summary.json carries SCENARIO.md's keys with their types, null for "never".
#include "legsync/io/summary_json.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "legsync/io/scenario_reader.hpp"

namespace legsync {
namespace {

TEST(SummaryJson, ContractKeysAndNullForNever) {
  Scenario scenario = paper_scenario();
  scenario.simulation.duration = 0.3;  // too short for joint 1 to synchronize
  const SimulationResult result = simulate(scenario);
  const RunMetrics metrics = compute_metrics(result.rows, scenario.sync_tolerance);
  const nlohmann::json summary = nlohmann::json::parse(format_summary_json(scenario, result, metrics));
  for (const char* key : {"name", "sync_time", "tracking_time", "rms_es", "rms_em", "max_abs_tau_m",
                          "max_abs_tau_s", "steps", "rhs_evaluations", "wall_time_s"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  EXPECT_EQ(summary["name"], "paper-circle");
  ASSERT_EQ(summary["sync_time"].size(), 2u);
  EXPECT_TRUE(summary["sync_time"][0].is_null());
  EXPECT_EQ(summary["steps"].get<long>(), result.statistics.accepted_steps);
  EXPECT_EQ(summary["rhs_evaluations"].get<long>(), result.statistics.rhs_evaluations);
  EXPECT_GT(summary["wall_time_s"].get<double>(), 0.0);
  EXPECT_EQ(summary["rms_es"][1].get<double>(), metrics.rms_es[1]);
}

}  // namespace
}  // namespace legsync
