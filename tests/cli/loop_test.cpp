// `legsync loop` run as a separate process (LEGSYNC_CLI): its report and its files. No timing
// is asserted (the machine's load decides it): only that every number is there and finite,
// that the counts add up (ticks = rate x duration, one CSV line per tick), and that bad input
// is refused naming the option.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../common/npy.hpp"
#include "cli_runner.hpp"
#include "legsync/io/csv_table.hpp"
#include "legsync/io/scenario_reader.hpp"

namespace legsync {
namespace {

namespace fs = std::filesystem;
using namespace cli_test;

class LoopCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("legsync-loop-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  fs::path dir_;
};

/// A {p50, p99, max, mean} object of finite numbers >= 0, in order.
void expect_distribution(const nlohmann::json& d, const std::string& name) {
  for (const char* key : {"p50", "p99", "max", "mean"}) {
    ASSERT_TRUE(d.contains(key) && d[key].is_number()) << name << "." << key;
    EXPECT_TRUE(std::isfinite(d[key].get<double>())) << name << "." << key;
    EXPECT_GE(d[key].get<double>(), 0.0) << name << "." << key;
  }
  EXPECT_LE(d["p50"].get<double>(), d["p99"].get<double>()) << name;
  EXPECT_LE(d["p99"].get<double>(), d["max"].get<double>()) << name;
}

TEST_F(LoopCliTest, HalfASecondAtOneKilohertzReportsTimingAndMetrics) {
  const fs::path out = dir_ / "out";
  const CliResult r = legsync("loop --rate 1000 --duration 0.5 --no-figures --out " + quote(out.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_CONTAINS(r.output, "1000 Hz for 0.5 s = 500 ticks");
  // Each request is either granted or said not to be, with the reason.
  EXPECT_TRUE(contains(r.output, "SCHED_FIFO: granted") || contains(r.output, "SCHED_FIFO: not granted: "))
      << r.output;
  EXPECT_TRUE(contains(r.output, "mlockall: granted") || contains(r.output, "mlockall: not granted: "))
      << r.output;
  for (const char* line : {"period jitter |T - 1 ms|  p50 ", "wake-up latency          p50 ",
                           "missed deadlines ", "sync time (slave)      joint 1 ",
                           "tracking time (master) joint 1 ", "RMS sync error ", "peak torque master "}) {
    EXPECT_CONTAINS(r.output, line);
  }
  EXPECT_CONTAINS(r.output, " of 500 (ticks that started after the next tick's release)");
  EXPECT_FALSE(fs::exists(out / "loop_jitter.png"));

  // loop_summary.json: the counts add up, every timing number is finite.
  const nlohmann::json summary = nlohmann::json::parse(read_text(out / "loop_summary.json"));
  EXPECT_EQ(summary["name"], "paper-circle");
  EXPECT_EQ(summary["ticks"], 500);
  EXPECT_EQ(summary["rows"], 501);
  EXPECT_DOUBLE_EQ(summary["rate_hz"].get<double>(), 1000.0);
  EXPECT_DOUBLE_EQ(summary["duration_s"].get<double>(), 0.5);
  EXPECT_EQ(summary["plant"]["integrator"], "rk4");
  EXPECT_EQ(summary["plant"]["substeps"], 10);
  EXPECT_EQ(summary["plant"]["steps"], 500 * 10);
  expect_distribution(summary["period_jitter_us"], "period_jitter_us");
  expect_distribution(summary["wake_latency_us"], "wake_latency_us");
  expect_distribution(summary["compute_us"], "compute_us");
  const long missed = summary["missed_deadlines"].get<long>();
  EXPECT_GE(missed, 0);
  EXPECT_LE(missed, 500);
  EXPECT_GE(summary["overruns"].get<long>(), 0);
  for (const char* leg : {"master", "slave"}) {
    long ticks = 0;
    for (const auto& [status, count] : summary["controller_status"][leg].items()) ticks += count.get<long>();
    EXPECT_EQ(ticks, 500) << leg;
    EXPECT_EQ(summary["controller_status"][leg]["non_finite_input"], 0) << leg;
  }
  for (const char* realtime : {"sched_fifo", "mlockall"}) {
    EXPECT_TRUE(summary["realtime"][realtime]["granted"].is_boolean()) << realtime;
    EXPECT_FALSE(summary["realtime"][realtime]["detail"].get<std::string>().empty()) << realtime;
  }
  // The sync metrics of `run`.
  for (const char* key : {"sync_time", "tracking_time"}) {
    ASSERT_EQ(summary[key].size(), 2u) << key;
    for (const auto& t : summary[key]) EXPECT_TRUE(t.is_null() || std::isfinite(t.get<double>())) << key;
  }
  for (const char* key : {"rms_es", "rms_em", "max_abs_tau_m", "max_abs_tau_s", "sync_tolerance_rad"}) {
    ASSERT_EQ(summary[key].size(), 2u) << key;
    for (const auto& v : summary[key]) EXPECT_TRUE(std::isfinite(v.get<double>())) << key;
  }
  // The torques are bounded by the constant gains of the paper scenario.
  EXPECT_LE(summary["max_abs_tau_s"][0].get<double>(), 1218.36);

  // loop.csv: one line per tick; timeseries.csv: the rows of `run`'s format, t = 0 ... 0.5.
  const CsvTable ticks = read_csv_table(out / "loop.csv");
  ASSERT_EQ(ticks.rows(), 500u);
  for (const char* column : {"latency_us", "compute_us", "wake_us"}) {
    for (double v : ticks.column(column)) ASSERT_TRUE(std::isfinite(v)) << column;
  }
  EXPECT_TRUE(std::isnan(ticks.column("period_us")[0]));  // the first tick has no period
  for (std::size_t i = 1; i < ticks.rows(); ++i) ASSERT_TRUE(std::isfinite(ticks.column("period_us")[i]));
  EXPECT_DOUBLE_EQ(ticks.column("release_us")[499], 499000.0);
  const CsvTable rows = read_csv_table(out / "timeseries.csv");
  ASSERT_EQ(rows.rows(), 501u);
  EXPECT_DOUBLE_EQ(rows.column("t").front(), 0.0);
  EXPECT_DOUBLE_EQ(rows.column("t").back(), 0.5);
  for (double v : rows.column("tau_s1")) ASSERT_TRUE(std::isfinite(v));
}

TEST_F(LoopCliTest, AntiPhaseAndAFasterRateRun) {
  // Anti-phase with a short period, so the slave's delayed reference is used within the run.
  std::string text(paper_scenario_text());
  const std::string mode = "mode = \"phase\"";
  ASSERT_NE(text.find(mode), std::string::npos);
  text.replace(text.find(mode), mode.size(), "mode = \"anti-phase\"\nperiod = 0.1");
  const fs::path file = dir_ / "anti.toml";
  std::ofstream(file) << text;
  const fs::path out = dir_ / "out";
  const CliResult r = legsync("loop " + quote(file.string()) +
                              " --rate 4000 --duration 0.25 --no-figures -q --out " + quote(out.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output, "");  // quiet
  const nlohmann::json summary = nlohmann::json::parse(read_text(out / "loop_summary.json"));
  EXPECT_EQ(summary["ticks"], 1000);
  EXPECT_EQ(summary["sync_mode"], "anti-phase");
  EXPECT_DOUBLE_EQ(summary["delay_s"].get<double>(), 0.05);
  EXPECT_EQ(summary["plant"]["substeps"], 3);  // 0.25 ms periods in substeps of at most 0.1 ms
  expect_distribution(summary["period_jitter_us"], "period_jitter_us");
}

TEST_F(LoopCliTest, TimeseriesNpyWritesTheSameRowsAsTheCsvWouldAndRemovesTheOldCsv) {
  const fs::path out = dir_ / "out";
  const std::string loop = "loop --rate 1000 --duration 0.2 --no-figures -q --out " + quote(out.string());
  ASSERT_EQ(legsync(loop).status, 0);
  ASSERT_TRUE(fs::exists(out / "timeseries.csv"));
  const CliResult r = legsync(loop + " --timeseries npy");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "timeseries.csv")) << "the earlier run's CSV is removed";
  const std::string npy = read_text(out / "timeseries.npy");
  ASSERT_GT(npy.size(), 10u);
  const std::size_t header = test::npy_data_offset(npy);
  const nlohmann::json summary = nlohmann::json::parse(read_text(out / "loop_summary.json"));
  // One record of 27 doubles per row of the loop's plant.
  EXPECT_EQ(npy.size(), header + summary["rows"].get<std::size_t>() * 27 * sizeof(double));
  EXPECT_GT(summary["rows"].get<std::size_t>(), 0u);
}

TEST_F(LoopCliTest, WithFiguresWritesTheJitterHistogram) {
  const fs::path out = dir_ / "out";
  const CliResult r = legsync("loop --rate 500 --duration 0.2 --out " + quote(out.string()));
  if (contains(r.output, "gnuplot with PNG output is needed")) GTEST_SKIP() << "no gnuplot here";
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_GT(fs::file_size(out / "loop_jitter.png"), 1000u);
  EXPECT_CONTAINS(r.output, "loop_jitter.png");
}

TEST_F(LoopCliTest, BadRatesAndDurationsAreBadInputNamingTheOption) {
  const struct {
    std::string args, expected;
  } cases[] = {
      {"--rate 0 --duration 1", "--rate"},
      {"--rate -5 --duration 1", "--rate"},
      {"--rate 1000 --duration 0", "--duration"},
      {"--rate 333 --duration 0.1", "whole number"},
      {"--rate 1000 --duration 1e6", "at most"},
      {"--rate abc", "rate"},
      {"--priority 0", "priority"},
  };
  for (const auto& c : cases) {
    const CliResult r = legsync("loop " + c.args + " --no-figures --out " + quote((dir_ / "out").string()));
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_CONTAINS(r.output, c.expected);
  }
  EXPECT_FALSE(fs::exists(dir_ / "out" / "loop_summary.json"));
}

TEST_F(LoopCliTest, HelpDescribesTheOptions) {
  const CliResult r = legsync("loop --help");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* option : {"--rate", "--duration", "--out", "--no-figures", "--priority", "--substeps"}) {
    EXPECT_CONTAINS(r.output, option);
  }
}

}  // namespace
}  // namespace legsync
