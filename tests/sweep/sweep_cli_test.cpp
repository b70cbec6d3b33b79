// `legsync sweep` as a separate process (LEGSYNC_CLI): exit codes and messages, a sweep killed
// with SIGKILL and started again, the figures, and (LEGSYNC_MPIEXEC) the same table from two
// MPI ranks.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <sstream>
#include <thread>

#include "../cli/cli_runner.hpp"
#include "legsync/sweep/run_sweep.hpp"
#include "sweep_test_support.hpp"

extern char** environ;  // NOLINT: POSIX, handed to the spawned legsync unchanged

namespace legsync {
namespace {

using namespace sweep_test;
using cli_test::legsync;
using cli_test::quote;

/// Twelve slave gains k[0] around the paper's, 3 s runs: long enough to be killed mid-way.
constexpr const char* kGainSpec = R"(name = "gain"
base = "paper"

[fixed]
simulation.duration = 3.0
simulation.output_dt = 0.01

[design]
type = "grid"

[[parameters]]
key = "slave.controller.k[0]"
relative = 0.3
count = 12
)";

/// A 3 x 2 grid with every status: boundary layers and slave masses, one of them refused.
constexpr const char* kGridSpec = R"(name = "grid"
base = "paper"

[fixed]
simulation.duration = 1.5
simulation.output_dt = 0.01

[design]
type = "grid"

[[parameters]]
key = "slave.controller.boundary_layer"
values = [0.02, 0.05, 0.4]

[[parameters]]
key = "slave.leg.me"
values = [7.75, -2.0]
)";

constexpr const char* kLhsSpec = R"(name = "monte-carlo"
base = "paper"

[fixed]
simulation.duration = 1.5
simulation.output_dt = 0.01

[design]
type = "latin-hypercube"
samples = 12
seed = 4

[[parameters]]
key = "slave.leg.me"
relative = 0.3

[[parameters]]
key = "slave.controller.boundary_layer"
min = 0.02
max = 0.4
spacing = "log"
)";

std::size_t finished_cases(const fs::path& out) {
  std::size_t n = 0;
  std::error_code error;
  for (fs::directory_iterator it(out / "cases", error), end; !error && it != end; it.increment(error)) {
    n += fs::exists(it->path() / kCaseResultFile) ? 1 : 0;
  }
  return n;
}

bool is_png(const fs::path& path) {
  const std::string head = read_text(path).substr(0, 8);
  return head == "\x89PNG\r\n\x1a\n";
}

class SweepCliTest : public SweepFolderTest {
 protected:
  fs::path spec(const std::string& name, const std::string& text) {
    write_text(dir_ / name, text);
    return dir_ / name;
  }
};

TEST_F(SweepCliTest, ABadSpecIsRefusedNamingItsKeyBeforeAnyCaseRuns) {
  const fs::path s = spec("bad.toml", replaced(kGainSpec, "slave.controller.k[0]", "slave.controller.kk[0]"));
  const auto r = legsync("sweep " + quote(s) + " --out " + quote(dir_ / "out"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_CONTAINS(r.output, "parameters[0].key");
  EXPECT_CONTAINS(r.output, "no key `kk` in [slave.controller]");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  const auto missing = legsync("sweep " + quote(dir_ / "none.toml") + " --out " + quote(dir_ / "out"));
  EXPECT_EQ(missing.status, 2) << missing.output;
  EXPECT_CONTAINS(missing.output, "cannot read the sweep spec");
}

TEST_F(SweepCliTest, KeptCasesTakeTheTimeseriesOptionWhichNeedsKeepCases) {
  const fs::path s = spec("spec.toml", kGridSpec);
  const std::string out = " --out " + quote(dir_ / "out") + " --no-figures";
  const auto alone = legsync("sweep " + quote(s) + out + " --timeseries npy");
  EXPECT_EQ(alone.status, 2) << alone.output;
  EXPECT_CONTAINS(alone.output, "--timeseries requires --keep-cases");
  const auto bad = legsync("sweep " + quote(s) + out + " --keep-cases --timeseries parquet");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_CONTAINS(bad.output, "parquet");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  const auto kept = legsync("sweep " + quote(s) + out + " --keep-cases --timeseries both");
  ASSERT_EQ(kept.status, 0) << kept.output;
  // Case 0 is ok (kGridSpec's valid masses come first), with both files.
  EXPECT_TRUE(fs::exists(dir_ / "out" / "cases" / "0" / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "cases" / "0" / "timeseries.npy"));
}

TEST_F(SweepCliTest, AFolderOfAnotherSpecIsRefusedUnlessRestarted) {
  const fs::path s = spec("spec.toml", kGridSpec);
  const std::string out = " --out " + quote(dir_ / "out") + " --no-figures";
  const auto first = legsync("sweep " + quote(s) + out);
  ASSERT_EQ(first.status, 0) << first.output;
  // Three slave masses of -2 kg, refused by the scenario reader; the others run.
  EXPECT_CONTAINS(first.output, "3 ok (");
  EXPECT_CONTAINS(first.output, "0 failed, 3 invalid");
  write_text(s, replaced(kGridSpec, "0.4]", "0.3]"));
  const auto refused = legsync("sweep " + quote(s) + out);
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_CONTAINS(refused.output, "holds the results of another sweep");
  EXPECT_CONTAINS(refused.output, "--restart");
  const auto restarted = legsync("sweep " + quote(s) + out + " --restart");
  EXPECT_EQ(restarted.status, 0) << restarted.output;
  EXPECT_EQ(column(read_text(dir_ / "out" / kSweepTableFile), "slave.controller.boundary_layer")[4], "0.3");
  // The same spec again: every case is skipped.
  const auto again = legsync("sweep " + quote(s) + out);
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_CONTAINS(again.output, "6 finished by an earlier run, skipped");
}

TEST_F(SweepCliTest, ASweepKilledMidWayResumesToTheTableOfAnUninterruptedOne) {
  const fs::path s = spec("spec.toml", kGainSpec);
  const fs::path killed = dir_ / "killed";
  // Start it in a child process, one thread, and kill it (SIGKILL: no clean-up at all) once
  // a few cases are done.
  std::vector<std::string> args = {LEGSYNC_CLI, "sweep", s.string(),     "--out", killed.string(),
                                   "--threads", "1",     "--no-figures", "-q"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(::posix_spawn(&pid, LEGSYNC_CLI, nullptr, nullptr, argv.data(), environ), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (finished_cases(killed) < 3 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep ended before it was killed: make its cases longer";
  const std::size_t done = finished_cases(killed);
  ASSERT_GE(done, 3u);
  ASSERT_LT(done, 12u);
  EXPECT_FALSE(fs::exists(killed / kSweepTableFile));

  const auto resumed = legsync("sweep " + quote(s) + " --out " + quote(killed) + " --no-figures --threads 2");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_CONTAINS(resumed.output, std::to_string(done) + " finished by an earlier run, skipped");
  const auto whole = legsync("sweep " + quote(s) + " --out " + quote(dir_ / "whole") + " --no-figures -q");
  ASSERT_EQ(whole.status, 0) << whole.output;
  const std::string table = read_text(dir_ / "whole" / kSweepTableFile);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 13);
  EXPECT_EQ(without_column(read_text(killed / kSweepTableFile), "wall_time_s"),
            without_column(table, "wall_time_s"));
}

TEST_F(SweepCliTest, AGridDrawsAHeatMapAndALatinHypercubeAHistogram) {
  const auto grid =
      legsync("sweep " + quote(spec("grid.toml", kGridSpec)) + " --out " + quote(dir_ / "grid"));
  ASSERT_EQ(grid.status, 0) << grid.output;
  EXPECT_CONTAINS(grid.output, kSweepHeatMapFile);
  EXPECT_TRUE(is_png(dir_ / "grid" / kSweepHeatMapFile));
  EXPECT_FALSE(fs::exists(dir_ / "grid" / kSweepHistogramFile));
  const auto lhs = legsync("sweep " + quote(spec("lhs.toml", kLhsSpec)) + " --out " + quote(dir_ / "lhs"));
  ASSERT_EQ(lhs.status, 0) << lhs.output;
  EXPECT_TRUE(is_png(dir_ / "lhs" / kSweepHistogramFile));
  EXPECT_CONTAINS(lhs.output, "12 ok");
}

TEST_F(SweepCliTest, AGaitSweepSaysHowCloseTheSlaveCameToTheOtherLeg) {
  // scenarios/walking.toml compares the slave with the left leg: the summary gives the spread
  // of that RMS over the cases scored, as the table holds it.
  const fs::path file =
      spec("gait.toml", "base = \"" + (fs::path(LEGSYNC_SCENARIOS) / "walking.toml").string() + "\"" +
                            "\n\n[design]\ntype = \"grid\"\n\n[[parameters]]\n"
                            "key = \"slave.controller.boundary_layer\"\nvalues = [0.05, 0.2]\n");
  const cli_test::CliResult r =
      legsync("sweep " + quote(file) + " --out " + quote(dir_ / "gait") + " --no-figures --threads 2");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string table = read_text(dir_ / "gait" / kSweepTableFile);
  std::vector<double> hip;
  for (const std::string& cell : column(table, "rms_other_leg_1")) hip.push_back(std::stod(cell));
  ASSERT_EQ(hip.size(), 2u);
  std::sort(hip.begin(), hip.end());
  std::ostringstream expected;
  expected << std::setprecision(4) << "RMS of the other leg minus the slave over the 2 cases scored: hip min "
           << hip[0] << ", median " << hip[1] << ", max " << hip[1] << " rad; knee min ";
  EXPECT_CONTAINS(r.output, expected.str());
  // A sweep without an other leg has no such line.
  const cli_test::CliResult paper = legsync("sweep " + quote(spec("grid.toml", kGridSpec)) + " --out " +
                                            quote(dir_ / "grid") + " --no-figures");
  EXPECT_EQ(paper.output.find("other leg"), std::string::npos) << paper.output;
}

#ifdef LEGSYNC_MPIEXEC
TEST_F(SweepCliTest, TwoMpiRanksWriteTheTableOfOneProcess) {
  const fs::path s = spec("grid.toml", kGridSpec);
  const auto single = legsync("sweep " + quote(s) + " --out " + quote(dir_ / "single") + " --no-figures -q");
  ASSERT_EQ(single.status, 0) << single.output;
  // Under LeakSanitizer the ranks' exit reports Open MPI's own allocations (its dlopen'ed
  // components', unsymbolized, so no suppression can name them): leak checking stays on for
  // the one-process run above, which runs the same sweep code, and is off for the ranks.
  const std::string command = "ASAN_OPTIONS=detect_leaks=0 " + quote(std::string(LEGSYNC_MPIEXEC)) +
                              " --oversubscribe --allow-run-as-root -np 2 " +
                              quote(std::string(LEGSYNC_CLI)) + " sweep " + quote(s) + " --out " +
                              quote(dir_ / "mpi") + " --no-figures 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) output.append(buffer, n);
  const int raw = ::pclose(pipe);
  ASSERT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << output;
  EXPECT_CONTAINS(output, "2 MPI ranks");
  EXPECT_EQ(without_column(read_text(dir_ / "mpi" / kSweepTableFile), "wall_time_s"),
            without_column(read_text(dir_ / "single" / kSweepTableFile), "wall_time_s"));
}
#endif

}  // namespace
}  // namespace legsync
