// Against an independent simulator: tests/data/reference holds tight-tolerance runs of the
// paper scenario, in phase and in anti-phase, from an independent implementation (scipy
// RK45; its README). At the same tolerances we must agree to 1e-6 rad and rad/s at every
// row (the reference's own error is about 3e-8) and give the same sync and tracking times
// to within one output step.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "legsync/io/csv_table.hpp"
#include "legsync/io/scenario_reader.hpp"
#include "legsync/metrics/sync_metrics.hpp"
#include "legsync/sim/simulate.hpp"

namespace legsync {
namespace {

const std::string kReference = std::string(LEGSYNC_TEST_DATA) + "/reference/";

std::optional<double> json_time(const nlohmann::json& value) {
  if (value.is_null()) return std::nullopt;
  return value.get<double>();
}

void compare_with_reference(const std::string& name) {
  const Scenario scenario = read_scenario_file(kReference + name + ".toml");
  const SimulationResult result = simulate(scenario);
  const CsvTable reference = read_csv_table(kReference + name + "/timeseries.csv");
  ASSERT_EQ(reference.rows(), result.rows.size());

  struct Column {
    const char* name;
    double (*ours)(const OutputRow&);
  };
  const Column columns[] = {
      {"qm1", [](const OutputRow& r) { return r.qm[0]; }},
      {"qm2", [](const OutputRow& r) { return r.qm[1]; }},
      {"dqm1", [](const OutputRow& r) { return r.dqm[0]; }},
      {"dqm2", [](const OutputRow& r) { return r.dqm[1]; }},
      {"qs1", [](const OutputRow& r) { return r.qs[0]; }},
      {"qs2", [](const OutputRow& r) { return r.qs[1]; }},
      {"dqs1", [](const OutputRow& r) { return r.dqs[0]; }},
      {"dqs2", [](const OutputRow& r) { return r.dqs[1]; }},
      {"qrs1", [](const OutputRow& r) { return r.qrs[0]; }},
      {"qrs2", [](const OutputRow& r) { return r.qrs[1]; }},
      {"qd1", [](const OutputRow& r) { return r.qd[0]; }},
      {"qd2", [](const OutputRow& r) { return r.qd[1]; }},
  };
  const std::vector<double>& time = reference.column("t");
  for (const Column& column : columns) {
    const std::vector<double>& theirs = reference.column(column.name);
    double worst = 0.0, worst_t = 0.0;
    for (std::size_t i = 0; i < theirs.size(); ++i) {
      ASSERT_NEAR(result.rows[i].t, time[i], 1e-12);
      const double difference = std::abs(column.ours(result.rows[i]) - theirs[i]);
      if (difference > worst) {
        worst = difference;
        worst_t = time[i];
      }
    }
    EXPECT_LT(worst, 1e-6) << name << " " << column.name << " differs by " << worst << " at t = " << worst_t;
  }

  nlohmann::json summary;
  std::ifstream(kReference + name + "/summary.json") >> summary;
  const RunMetrics metrics = compute_metrics(result.rows, scenario.sync_tolerance);
  const double output_step = scenario.simulation.output_dt;
  for (int joint = 0; joint < 2; ++joint) {
    const auto sync = json_time(summary["sync_time"][joint]);
    const auto tracking = json_time(summary["tracking_time"][joint]);
    ASSERT_EQ(sync.has_value(), metrics.sync_time[joint].has_value()) << name << " sync joint " << joint + 1;
    if (sync) {
      EXPECT_NEAR(*metrics.sync_time[joint], *sync, output_step * 1.001);
    }
    ASSERT_EQ(tracking.has_value(), metrics.tracking_time[joint].has_value())
        << name << " tracking " << joint + 1;
    if (tracking) {
      EXPECT_NEAR(*metrics.tracking_time[joint], *tracking, output_step * 1.001);
    }
    EXPECT_NEAR(metrics.rms_es[joint], summary["rms_es"][joint].get<double>(), 1e-7);
    EXPECT_NEAR(metrics.rms_em[joint], summary["rms_em"][joint].get<double>(), 1e-7);
    EXPECT_NEAR(metrics.max_abs_tau_s[joint], summary["max_abs_tau_s"][joint].get<double>(), 1e-9);
  }
}

TEST(IndependentSimulator, PaperScenarioInPhaseAtTightTolerance) { compare_with_reference("paper-tight"); }

TEST(IndependentSimulator, PaperScenarioInAntiPhaseAtTightTolerance) {
  compare_with_reference("paper-antiphase");
}

}  // namespace
}  // namespace legsync
