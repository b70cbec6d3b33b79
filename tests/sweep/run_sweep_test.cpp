// Real sweeps of the paper scenario (cut to 2 s, rows every 10 ms so they run in tens of
// milliseconds a case): the base case against a plain simulate, each status, the table's
// independence of the thread count and of the number of ranks, resuming, and the result file.
#include "legsync/sweep/run_sweep.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <barrier>
#include <cmath>
#include <cstring>
#include <mutex>
#include <thread>

#include "../common/npy.hpp"
#include "legsync/metrics/gait_metrics.hpp"
#include "legsync/metrics/sync_metrics.hpp"
#include "legsync/sim/simulate.hpp"
#include "legsync/sweep/case_result.hpp"
#include "sweep_test_support.hpp"

namespace legsync {
namespace {

using namespace sweep_test;

/// Five boundary layers of the slave, 0.03 to 0.07 rad/s, the paper's 0.05 in the middle.
constexpr const char* kBoundaryLayerSpec = R"(name = "boundary-layer"
base = "paper"

[fixed]
simulation.duration = 2.0
simulation.output_dt = 0.01

[design]
type = "grid"

[[parameters]]
key = "slave.controller.boundary_layer"
relative = 0.4
count = 5
)";

/// Every status: an rk4 base (1 s), a step that is stable and one that diverges, and a slave
/// mass the reader accepts and one it refuses.
constexpr const char* kMixedSpec = R"(base = "rk4.toml"

[design]
type = "grid"

[[parameters]]
key = "simulation.step"
values = [0.0005, 0.05]

[[parameters]]
key = "slave.leg.me"
values = [7.75, -1.0]
)";

std::string rk4_scenario() {
  std::string text = short_paper("1.0", "0.01");
  text = replaced(text, "integrator = \"dopri5\"", "integrator = \"rk4\"\nstep = 0.001");
  text = replaced(text, "rtol       = 1e-3\n", "");
  text = replaced(text, "atol       = 1e-6\n", "");
  return replaced(text, "max_step   = 0.01\n", "");
}

class RunSweepTest : public SweepFolderTest {
 protected:
  SweepSpec spec(const std::string& text) {
    write_text(dir_ / "rk4.toml", rk4_scenario());
    return parse_sweep_spec(text, dir_ / "spec.toml");
  }
  SweepSummary sweep(const SweepSpec& s, const std::string& folder, int threads, bool restart = false,
                     bool keep = false, TimeseriesFormat timeseries = TimeseriesFormat::csv) {
    SweepOptions options;
    options.out = dir_ / folder;
    options.threads = threads;
    options.restart = restart;
    options.keep_case_files = keep;
    options.case_timeseries = timeseries;
    return run_sweep(s, options);
  }
  std::string table(const std::string& folder) { return read_text(dir_ / folder / kSweepTableFile); }
};

TEST_F(RunSweepTest, TheBaseCaseIsAPlainRunOfTheBaseScenario) {
  // The same scenario by another road: the paper's text edited, read, simulated, measured.
  // The whole 15 s run, so that the signals' amplitudes, and with them the sync tolerance
  // (1 % of each), are the paper's.
  const SweepSpec s = spec(replaced(kBoundaryLayerSpec, "duration = 2.0", "duration = 15.0"));
  const std::vector<SweepCase> cases = expand_cases(s);
  ASSERT_EQ(cases.size(), 5u);
  ASSERT_EQ(cases[2].values[0], 0.05);
  const Scenario plain = parse_scenario(short_paper("15.0", "0.01"));
  const SimulationResult run = simulate(plain);
  const RunMetrics expected = compute_metrics(run.rows, plain.sync_tolerance);
  ASSERT_TRUE(expected.sync_time[0].has_value());
  // The paper's slave synchronizes joint 1 in about 0.59 s (0.586 s at 1 ms rows; these rows
  // are 10 ms apart) and joint 2 from the start.
  EXPECT_NEAR(*expected.sync_time[0], 0.59, 0.011);
  EXPECT_EQ(expected.sync_time[1], 0.0);

  const CaseResult result = run_case(s, cases[2]);
  ASSERT_EQ(result.status, CaseStatus::ok) << result.message;
  ASSERT_TRUE(result.metrics.has_value());
  EXPECT_EQ(result.metrics->sync_time, expected.sync_time);
  EXPECT_EQ(result.metrics->tracking_time, expected.tracking_time);
  EXPECT_EQ(result.metrics->rms_es, expected.rms_es);
  EXPECT_EQ(result.metrics->max_abs_tau_s, expected.max_abs_tau_s);
  EXPECT_EQ(result.statistics.accepted_steps, run.statistics.accepted_steps);
  EXPECT_EQ(result.statistics.rhs_evaluations, run.statistics.rhs_evaluations);

  // And the sweep's table says the same of case 2.
  const SweepSummary summary = sweep(s, "out", 2);
  ASSERT_TRUE(summary.complete);
  EXPECT_EQ(summary.ok, 5u);
  const std::string t = table("out");
  EXPECT_EQ(column(t, "slave.controller.boundary_layer")[2], "0.05");
  EXPECT_EQ(std::stod(column(t, "sync_time_1")[2]), *expected.sync_time[0]);
  EXPECT_EQ(column(t, "sync_time_2")[2], "0");
  EXPECT_EQ(std::stol(column(t, "steps")[2]), run.statistics.accepted_steps);
  EXPECT_EQ(summary.results[2].metrics->sync_time, expected.sync_time);
}

TEST_F(RunSweepTest, EveryStatusWithItsReason) {
  const SweepSpec s = spec(kMixedSpec);
  const SweepSummary summary = sweep(s, "out", 2);
  ASSERT_TRUE(summary.complete);
  ASSERT_EQ(summary.results.size(), 4u);
  // (step, me): (0.5 ms, 7.75) runs; (0.5 ms, -1) and (50 ms, -1) are refused; (50 ms, 7.75)
  // diverges (the saturated slave's loop is stable to rk4 steps of about 0.46 ms).
  EXPECT_EQ(summary.results[0].status, CaseStatus::ok) << summary.results[0].message;
  EXPECT_EQ(summary.results[1].status, CaseStatus::invalid);
  EXPECT_EQ(summary.results[2].status, CaseStatus::failed);
  EXPECT_EQ(summary.results[3].status, CaseStatus::invalid);
  EXPECT_NE(summary.results[1].message.find("slave.leg.me"), std::string::npos) << summary.results[1].message;
  EXPECT_NE(summary.results[2].message.find("t = "), std::string::npos) << summary.results[2].message;
  EXPECT_EQ(summary.ok, 1u);
  EXPECT_EQ(summary.failed, 1u);
  EXPECT_EQ(summary.invalid, 2u);
  const std::string t = table("out");
  EXPECT_EQ(column(t, "status"), (std::vector<std::string>{"ok", "invalid", "failed", "invalid"}));
  // No measures for a case that did not run to the end.
  EXPECT_EQ(column(t, "sync_time_1")[2], "");
  EXPECT_EQ(column(t, "steps")[1], "");
  EXPECT_NE(column(t, "message")[1].find("slave.leg.me"), std::string::npos);
}

TEST_F(RunSweepTest, TheTableDoesNotDependOnTheNumberOfThreads) {
  const SweepSpec s = spec(kMixedSpec);
  const SweepSummary one = sweep(s, "one", 1);
  const SweepSummary two = sweep(s, "two", 2);
  const SweepSummary four = sweep(s, "four", 4);
  EXPECT_EQ(one.threads, 1);
  EXPECT_EQ(two.threads, 2);
  EXPECT_EQ(four.threads, 4);
  EXPECT_EQ(without_column(table("one"), "wall_time_s"), without_column(table("two"), "wall_time_s"));
  EXPECT_EQ(without_column(table("one"), "wall_time_s"), without_column(table("four"), "wall_time_s"));
  const SweepSpec b = spec(kBoundaryLayerSpec);
  (void)sweep(b, "b1", 1);
  (void)sweep(b, "b2", 2);
  EXPECT_EQ(without_column(table("b1"), "wall_time_s"), without_column(table("b2"), "wall_time_s"));
}

TEST_F(RunSweepTest, ResumingSkipsFinishedCasesAndGivesTheSameTable) {
  const SweepSpec s = spec(kBoundaryLayerSpec);
  const SweepSummary first = sweep(s, "out", 2);
  EXPECT_EQ(first.skipped, 0u);
  const std::string complete = table("out");
  // A sweep killed after some cases: two results missing, a temporary left behind, no table.
  fs::remove(dir_ / "out" / "cases" / "1" / kCaseResultFile);
  fs::remove(dir_ / "out" / "cases" / "4" / kCaseResultFile);
  write_text(dir_ / "out" / "cases" / "4" / "result.json.tmp-1", "{\"partial");
  fs::remove(dir_ / "out" / kSweepTableFile);
  const SweepSummary second = sweep(s, "out", 2);
  EXPECT_TRUE(second.complete);
  EXPECT_EQ(second.skipped, 3u);
  for (const std::size_t i : {0u, 2u, 3u}) EXPECT_TRUE(second.results[i].resumed) << i;
  EXPECT_FALSE(second.results[1].resumed);
  EXPECT_FALSE(second.results[4].resumed);
  EXPECT_FALSE(fs::exists(dir_ / "out" / "cases" / "4" / "result.json.tmp-1"));
  EXPECT_EQ(without_column(table("out"), "wall_time_s"), without_column(complete, "wall_time_s"));
  // The resumed cases' wall times are their first run's.
  EXPECT_EQ(column(table("out"), "wall_time_s")[0], column(complete, "wall_time_s")[0]);
  // A result file that does not read back (truncated by a crash of the file system) is run again.
  write_text(dir_ / "out" / "cases" / "2" / kCaseResultFile, "{\"format\": \"legsync sweep case 2\"");
  const SweepSummary third = sweep(s, "out", 1);
  EXPECT_EQ(third.skipped, 4u);
  EXPECT_EQ(without_column(table("out"), "wall_time_s"), without_column(complete, "wall_time_s"));
}

TEST_F(RunSweepTest, AnotherSpecInTheFolderIsRefusedUnlessRestarted) {
  const SweepSpec s = spec(kBoundaryLayerSpec);
  (void)sweep(s, "out", 2);
  const SweepSpec changed = spec(replaced(kBoundaryLayerSpec, "count = 5", "count = 3"));
  try {
    (void)sweep(changed, "out", 2);
    ADD_FAILURE() << "a changed spec resumed another spec's results";
  } catch (const SweepFolderError& error) {
    EXPECT_NE(std::string(error.what()).find("5 finished cases"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("--restart"), std::string::npos) << error.what();
  }
  // The refused run left the results alone.
  EXPECT_TRUE(fs::exists(dir_ / "out" / "cases" / "4" / kCaseResultFile));
  const SweepSummary restarted = sweep(changed, "out", 2, true);
  EXPECT_EQ(restarted.skipped, 0u);
  EXPECT_EQ(restarted.results.size(), 3u);
  EXPECT_FALSE(fs::exists(dir_ / "out" / "cases" / "4"));
  EXPECT_EQ(read_text(dir_ / "out" / kSweepSpecCopy), changed.text);
  EXPECT_EQ(read_text(dir_ / "out" / kSweepBaseCopy), std::string(paper_scenario_text()));
}

TEST_F(RunSweepTest, KeptCaseFilesHoldTheCasesRun) {
  const SweepSpec s = spec(kBoundaryLayerSpec);
  const SweepSummary summary = sweep(s, "out", 2, false, true);
  const fs::path case2 = dir_ / "out" / "cases" / "2";
  ASSERT_TRUE(fs::exists(case2 / "timeseries.csv"));
  // summary.json as `legsync run` writes it, with the case in its name.
  const std::string summary_json = read_text(case2 / "summary.json");
  EXPECT_NE(summary_json.find("\"name\": \"paper-circle (sweep case 2)\""), std::string::npos)
      << summary_json;
  EXPECT_NE(summary_json.find("\"sync_time\""), std::string::npos);
  // 2 s at 10 ms: 201 rows and the header.
  const std::string csv = read_text(case2 / "timeseries.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 202);
  // Without the files an ok case is not finished for a sweep that keeps them.
  fs::remove(case2 / "summary.json");
  const SweepSummary again = sweep(s, "out", 2, false, true);
  EXPECT_EQ(again.skipped, 4u);
  EXPECT_TRUE(fs::exists(case2 / "summary.json"));
  EXPECT_EQ(summary.skipped, 0u);
}

TEST_F(RunSweepTest, KeptCasesHoldTheTimeseriesFormatAskedForAndAnotherFormatRunsThemAgain) {
  const SweepSpec s = spec(kBoundaryLayerSpec);
  const fs::path case2 = dir_ / "out" / "cases" / "2";
  const SweepSummary csv = sweep(s, "out", 2, false, true, TimeseriesFormat::csv);
  ASSERT_TRUE(csv.complete);
  const std::string csv_text = read_text(case2 / "timeseries.csv");
  // npy: a kept case without timeseries.npy is not finished for this sweep, so every case runs
  // again, and its folder then holds the .npy and no CSV of the run before.
  const SweepSummary npy = sweep(s, "out", 2, false, true, TimeseriesFormat::npy);
  EXPECT_EQ(npy.skipped, 0u);
  EXPECT_FALSE(fs::exists(case2 / "timeseries.csv"));
  ASSERT_TRUE(fs::exists(case2 / "timeseries.npy"));
  // 201 records of 27 doubles after the header, the same rows as the CSV.
  const std::string npy_bytes = read_text(case2 / "timeseries.npy");
  const std::size_t header = test::npy_data_offset(npy_bytes);
  ASSERT_EQ(npy_bytes.size(), header + 201 * 27 * sizeof(double));
  const std::string last_line = csv_text.substr(csv_text.rfind('\n', csv_text.size() - 2) + 1);
  double last_t = 0.0;
  std::memcpy(&last_t, npy_bytes.data() + header + 200 * 27 * sizeof(double), sizeof last_t);
  EXPECT_EQ(last_t, std::stod(last_line.substr(0, last_line.find(','))));
  EXPECT_EQ(last_t, 2.0);
  // The same format again: every case is finished.
  EXPECT_EQ(sweep(s, "out", 2, false, true, TimeseriesFormat::npy).skipped, 5u);
  // both: the CSV is missing, so they run again and keep both files.
  EXPECT_EQ(sweep(s, "out", 2, false, true, TimeseriesFormat::both).skipped, 0u);
  EXPECT_EQ(read_text(case2 / "timeseries.csv"), csv_text);
  EXPECT_EQ(read_text(case2 / "timeseries.npy"), npy_bytes);
  (void)sweep(s, "plain", 1);
  EXPECT_EQ(without_column(table("out"), "wall_time_s"), without_column(table("plain"), "wall_time_s"))
      << "the table does not depend on the files kept";
}

TEST_F(RunSweepTest, ACaseResultReadsBackBitForBit) {
  const SweepSpec s = spec(kBoundaryLayerSpec);
  CaseResult r = run_case(s, expand_cases(s)[1]);
  ASSERT_EQ(r.status, CaseStatus::ok);
  r.warnings = {"a warning, with a comma", "and \"quotes\"\nand a line break"};
  const std::string text = format_case_result(r, s.hash);
  EXPECT_EQ(text.find('\n'), std::string::npos);
  const CaseResult back = parse_case_result(text, s.hash);
  EXPECT_EQ(back.index, r.index);
  EXPECT_EQ(back.values, r.values);
  EXPECT_EQ(back.status, r.status);
  EXPECT_EQ(back.warnings, r.warnings);
  EXPECT_EQ(back.wall_time_s, r.wall_time_s);
  EXPECT_EQ(back.metrics->sync_time, r.metrics->sync_time);
  EXPECT_EQ(back.metrics->tracking_time, r.metrics->tracking_time);
  EXPECT_EQ(back.metrics->rms_es, r.metrics->rms_es);
  EXPECT_EQ(back.metrics->rms_em, r.metrics->rms_em);
  EXPECT_EQ(back.metrics->max_abs_tau_m, r.metrics->max_abs_tau_m);
  EXPECT_EQ(back.metrics->max_abs_tau_s, r.metrics->max_abs_tau_s);
  EXPECT_EQ(back.metrics->sync_tolerance, r.metrics->sync_tolerance);
  EXPECT_EQ(back.statistics.accepted_steps, r.statistics.accepted_steps);
  EXPECT_EQ(back.statistics.rejected_steps, r.statistics.rejected_steps);
  // The same table from the result and from what was read back.
  EXPECT_EQ(format_sweep_table(s, std::span(&r, 1)), format_sweep_table(s, std::span(&back, 1)));
  EXPECT_THROW((void)parse_case_result(text, "0000000000000000"), std::invalid_argument);
  EXPECT_THROW((void)parse_case_result(text.substr(0, text.size() / 2), s.hash), std::invalid_argument);
}

TEST_F(RunSweepTest, AGaitSweepTabulatesHowCloseTheSlaveCameToTheOtherLeg) {
  // scenarios/walking.toml compares the slave with the person's left leg: two slave boundary
  // layers, and a slave mass the reader refuses (no measures for it).
  const std::string gait_spec = "base = \"" + (fs::path(LEGSYNC_SCENARIOS) / "walking.toml").string() +
                                "\"\n\n[design]\ntype = \"grid\"\n\n"
                                "[[parameters]]\nkey = \"slave.controller.boundary_layer\"\n"
                                "values = [0.05, 0.2]\n\n"
                                "[[parameters]]\nkey = \"slave.leg.me\"\nvalues = [2.5, -1.0]\n";
  const SweepSpec s = parse_sweep_spec(gait_spec, dir_ / "gait.toml");
  EXPECT_TRUE(s.compares_other_leg);
  const SweepSummary summary = sweep(s, "gait", 2);
  ASSERT_TRUE(summary.complete);
  ASSERT_EQ(summary.results.size(), 4u);
  const std::string t = table("gait");
  const std::string header = t.substr(0, t.find('\n'));
  EXPECT_NE(header.find(",max_abs_tau_s_2,rms_other_leg_1,rms_other_leg_2,steps,"), std::string::npos)
      << header;
  const std::vector<SweepCase> cases = expand_cases(s);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE("case " + std::to_string(i));
    const CaseResult& r = summary.results[i];
    if (cases[i].values[1] < 0.0) {
      EXPECT_EQ(r.status, CaseStatus::invalid);
      EXPECT_FALSE(r.other_leg.has_value());
      EXPECT_EQ(column(t, "rms_other_leg_1")[i], "");
      continue;
    }
    ASSERT_EQ(r.status, CaseStatus::ok) << r.message;
    // The case's own run, measured as `legsync run` measures it for summary.json.
    const Scenario scenario = case_scenario(s, cases[i]);
    const std::optional<OtherLegMetrics> expected = other_leg_metrics(scenario, simulate(scenario));
    ASSERT_TRUE(expected.has_value());
    ASSERT_TRUE(r.other_leg.has_value());
    EXPECT_EQ(r.other_leg->rms_slave, expected->rms_slave);
    EXPECT_EQ(r.other_leg->rms_reference, expected->rms_reference);
    EXPECT_EQ(r.other_leg->rows, expected->rows);
    EXPECT_EQ(std::stod(column(t, "rms_other_leg_1")[i]), expected->rms_slave[0]);
    EXPECT_EQ(std::stod(column(t, "rms_other_leg_2")[i]), expected->rms_slave[1]);
    // Walking's slave stays within a few degrees of the other leg (docs/gait.md).
    EXPECT_LT(expected->rms_slave.maxCoeff(), 0.2);
    // The result file reads back with it, bit for bit, and makes the same table.
    const CaseResult back = parse_case_result(format_case_result(r, s.hash), s.hash);
    ASSERT_TRUE(back.other_leg.has_value());
    EXPECT_EQ(back.other_leg->rms_slave, r.other_leg->rms_slave);
    EXPECT_EQ(back.other_leg->rms_reference, r.other_leg->rms_reference);
    EXPECT_EQ(back.other_leg->scored_from, r.other_leg->scored_from);
    EXPECT_EQ(back.other_leg->period, r.other_leg->period);
    EXPECT_EQ(back.other_leg->rows, r.other_leg->rows);
    EXPECT_EQ(format_sweep_table(s, std::span(&r, 1)), format_sweep_table(s, std::span(&back, 1)));
  }
  // A result file of the format before "other_leg" (1) is not read back on resume: its case
  // runs again, and the table is the same.
  const fs::path file = dir_ / "gait" / "cases" / "0" / kCaseResultFile;
  std::string old_result = replaced(read_text(file), "legsync sweep case 2", "legsync sweep case 1");
  old_result.erase(old_result.find(",\"other_leg\":{"),
                   old_result.find("},\"rejected_steps\"") + 1 - old_result.find(",\"other_leg\":{"));
  ASSERT_EQ(old_result.find("other_leg"), std::string::npos) << old_result;
  write_text(file, old_result);
  const SweepSummary resumed = sweep(s, "gait", 2);
  ASSERT_TRUE(resumed.complete);
  EXPECT_EQ(resumed.skipped, 3u);
  EXPECT_EQ(without_column(table("gait"), "wall_time_s"), without_column(t, "wall_time_s"));
  // A sweep of the paper, which has no other leg, has no such columns.
  EXPECT_FALSE(spec(kBoundaryLayerSpec).compares_other_leg);
  EXPECT_EQ(format_sweep_table(spec(kBoundaryLayerSpec), {}).find("other_leg"), std::string::npos);
}

TEST_F(RunSweepTest, TheTableQuotesAMessageWithACommaOrQuote) {
  const SweepSpec s = spec(kBoundaryLayerSpec);
  CaseResult r;
  r.index = 0;
  r.values = {0.05};
  r.status = CaseStatus::failed;
  r.message = "simulation: a \"step\" too small, at t = 1 s";
  r.wall_time_s = 0.25;
  EXPECT_EQ(
      format_sweep_table(s, std::span(&r, 1)),
      "case,slave.controller.boundary_layer,status,sync_time_1,sync_time_2,tracking_time_1,tracking_time_2,"
      "rms_es_1,rms_es_2,max_abs_tau_s_1,max_abs_tau_s_2,steps,wall_time_s,message\n"
      "0,0.05,failed,,,,,,,,,,0.25,\"simulation: a \"\"step\"\" too small, at t = 1 s\"\n");
}

TEST_F(RunSweepTest, ProgressIsReportedOnTheCallingThreadAndEndsFinished) {
  const SweepSpec s = spec(kBoundaryLayerSpec);
  SweepOptions options;
  options.out = dir_ / "out";
  options.threads = 2;
  options.progress_interval_s = 0.001;
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<SweepProgress> reports;
  bool on_caller = true;
  options.progress = [&](const SweepProgress& p) {
    on_caller = on_caller && std::this_thread::get_id() == caller;
    reports.push_back(p);
  };
  (void)run_sweep(s, options);
  ASSERT_FALSE(reports.empty());
  EXPECT_TRUE(on_caller);
  EXPECT_TRUE(reports.back().finished);
  EXPECT_EQ(reports.back().done, 5u);
  EXPECT_EQ(reports.back().total, 5u);
  for (std::size_t i = 1; i < reports.size(); ++i) EXPECT_GE(reports[i].done, reports[i - 1].done);
}

TEST_F(RunSweepTest, AStopRequestLeavesAResumableFolderAndNoTable) {
  const SweepSpec s = spec(kBoundaryLayerSpec);
  std::stop_source stop;
  stop.request_stop();
  SweepOptions options;
  options.out = dir_ / "out";
  options.threads = 1;
  options.stop = stop.get_token();
  const SweepSummary stopped = run_sweep(s, options);
  EXPECT_FALSE(stopped.complete);
  EXPECT_FALSE(fs::exists(dir_ / "out" / kSweepTableFile));
  EXPECT_TRUE(stopped.table.empty());
  const SweepSummary resumed = sweep(s, "out", 1);
  EXPECT_TRUE(resumed.complete);
  EXPECT_EQ(resumed.results.size(), 5u);
}

/// Ranks as threads of this process, for the split and the gather without MPI: every
/// collective waits at a barrier for all of them.
class ThreadRanks {
 public:
  explicit ThreadRanks(int size)
      : size_(size),
        barrier_(size),
        values_(static_cast<std::size_t>(size)),
        texts_(static_cast<std::size_t>(size)) {}

  class Rank final : public SweepCommunicator {
   public:
    Rank(ThreadRanks& all, int rank) : all_(all), rank_(rank) {}
    [[nodiscard]] int rank() const override { return rank_; }
    [[nodiscard]] int size() const override { return all_.size_; }
    [[nodiscard]] bool all(bool value) override {
      all_.values_[static_cast<std::size_t>(rank_)] = value;
      all_.barrier_.arrive_and_wait();
      bool every = true;
      for (const bool v : all_.values_) every = every && v;
      all_.barrier_.arrive_and_wait();
      return every;
    }
    [[nodiscard]] std::vector<std::string> gather(const std::string& text) override {
      all_.texts_[static_cast<std::size_t>(rank_)] = text;
      all_.barrier_.arrive_and_wait();
      std::vector<std::string> texts = rank_ == 0 ? all_.texts_ : std::vector<std::string>{};
      all_.barrier_.arrive_and_wait();
      return texts;
    }

   private:
    ThreadRanks& all_;
    int rank_;
  };

 private:
  int size_;
  std::barrier<> barrier_;
  std::vector<char> values_;
  std::vector<std::string> texts_;
};

TEST_F(RunSweepTest, RanksSplitTheCasesAndRankZeroWritesTheSameTable) {
  const SweepSpec s = spec(kMixedSpec);
  (void)sweep(s, "single", 2);
  constexpr int kRanks = 3;
  ThreadRanks ranks(kRanks);
  std::vector<SweepSummary> summaries(kRanks);
  std::vector<std::string> errors(kRanks);
  {
    std::vector<std::jthread> threads;
    for (int r = 0; r < kRanks; ++r) {
      threads.emplace_back([&, r] {
        ThreadRanks::Rank rank(ranks, r);
        SweepOptions options;
        options.out = dir_ / "ranks";
        options.threads = 1;
        options.communicator = &rank;
        try {
          summaries[static_cast<std::size_t>(r)] = run_sweep(s, options);
        } catch (const std::exception& e) {
          errors[static_cast<std::size_t>(r)] = e.what();
        }
      });
    }
  }
  for (const std::string& e : errors) EXPECT_EQ(e, "");
  EXPECT_EQ(summaries[0].results.size(), 4u);
  EXPECT_EQ(summaries[0].table, dir_ / "ranks" / kSweepTableFile);
  // Rank r ran the cases whose index % 3 == r.
  EXPECT_EQ(summaries[1].results.size(), 1u);
  EXPECT_EQ(summaries[1].results[0].index, 1u);
  EXPECT_TRUE(summaries[1].table.empty());
  EXPECT_EQ(without_column(table("ranks"), "wall_time_s"), without_column(table("single"), "wall_time_s"));
}

}  // namespace
}  // namespace legsync
