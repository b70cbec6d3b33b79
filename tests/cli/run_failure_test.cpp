// Runs that go wrong, through the command line: each says what went wrong with its time and
// state (or its file), exits 1, and leaves no file that looks complete (no timeseries.csv,
// no summary.json, no temporary). The failures: a derivative that is not finite, a step size
// underflow, a leg that leaves its workspace (scenario.hpp, kMaxJointSpeed and
// kMaxJointError), an output folder that cannot be written, and a full disk (RLIMIT_FSIZE
// with SIGXFSZ ignored, so that write() fails with EFBIG as it fails with ENOSPC on a full
// disk).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "legsync/io/csv_table.hpp"
#include "legsync/io/scenario_reader.hpp"

namespace legsync {
namespace {

namespace fs = std::filesystem;
using namespace cli_test;

constexpr int kExitRunFailed = 1;

/// `text` with the first `from` replaced by `to` (which must be there).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("\"" + from + "\" is not in the scenario");
  return text.replace(at, from.size(), to);
}

std::string paper_with_duration(const std::string& duration) {
  return replaced(std::string(paper_scenario_text()), "duration   = 15.0", "duration   = " + duration);
}

/// rk4 at a step far beyond its stability limit (as cli_test.cpp's): the slave runs away.
std::string diverging_rk4() {
  std::string text = paper_with_duration("1.0");
  text = replaced(text, "integrator = \"dopri5\"", "integrator = \"rk4\"\nstep = 0.05");
  text = replaced(text, "rtol       = 1e-3\n", "");
  text = replaced(text, "atol       = 1e-6\n", "");
  return replaced(text, "max_step   = 0.01\n", "");
}

/// Runs legsync with `args` (unquoted, one per element) under RLIMIT_FSIZE = `bytes`, with
/// SIGXFSZ ignored (an ignored signal stays ignored across exec).
CliResult legsync_with_file_size_limit(const std::vector<std::string>& args, rlim_t bytes) {
  std::vector<std::string> strings{LEGSYNC_CLI};
  strings.insert(strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{bytes, bytes};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  CliResult result;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof buffer)) > 0;) result.output.append(buffer, n);
  ::close(fds[0]);
  int raw = 0;
  ::waitpid(pid, &raw, 0);
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return result;
}

/// A fresh folder per test, removed afterwards.
class RunFailureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("legsync-fail-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
            "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "out");
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  fs::path scenario(const std::string& text) {
    write_text(dir_ / "scenario.toml", text);
    return dir_ / "scenario.toml";
  }
  /// Runs `legsync run --no-figures SCENARIO --out dir/out`.
  CliResult run(const std::string& text) {
    return legsync("run --no-figures " + quote(scenario(text)) + " --out " + quote(dir_ / "out"));
  }
  /// Nothing at all in the output folder: no result, no temporary.
  void expect_nothing_left() const {
    std::vector<std::string> left;
    for (const auto& entry : fs::directory_iterator(dir_ / "out")) left.push_back(entry.path().filename());
    EXPECT_TRUE(left.empty()) << "left behind: " << (left.empty() ? "" : left.front());
  }
  fs::path dir_;
};

/// "at t = T s, state [8 numbers]" in `output`; returns T.
double time_and_state_in(const std::string& output) {
  static const std::regex pattern(R"(at t = ([-+0-9.e]+) s, state \[([^\]]*)\])");
  std::smatch match;
  if (!std::regex_search(output, match, pattern)) {
    ADD_FAILURE() << "no time and state in:\n" << output;
    return -1.0;
  }
  const std::string state = match[2];
  EXPECT_EQ(std::count(state.begin(), state.end(), ','), 7) << state;
  return std::stod(match[1]);
}

TEST_F(RunFailureTest, NonFiniteDerivativeNamesTimeAndState) {
  // The master's gains at the top of a double's range: its first acceleration H^-1 tau
  // overflows, at t = 0.
  const CliResult r =
      run(replaced(paper_with_duration("1.0"), "k              = [127.25, 42.67]", "k = [1.7e308, 1.7e308]"));
  EXPECT_EQ(r.status, kExitRunFailed) << r.output;
  EXPECT_CONTAINS(r.output, "the run failed");
  EXPECT_CONTAINS(r.output, "not finite");
  EXPECT_EQ(time_and_state_in(r.output), 0.0);
  expect_nothing_left();
}

TEST_F(RunFailureTest, StepSizeUnderflowNamesTimeAndState) {
  // A derivative that jumps once, late enough that 16 eps |t| is not tiny: the master's
  // `sign` switching with lambda = 1e-6 on a path at rest (omega = 0). It starts moving
  // (dq = 1 rad/s), so the sliding surface sigma = de + lambda e is first crossed after
  // about 0.04 s, where its speed dq = lambda e is about 1e-7 rad/s. The jump of
  // ddq there, about 2 k / H = 36 rad/s^2, makes the error of any step across it at least
  // 16 eps t 36 / 40: far above rtol |dq| = 1e-13 x 1e-7 (atol 1e-300 does not help). Not
  // a chattering run: the step size collapses at the first switch.
  std::string text = paper_with_duration("1.0");
  text = replaced(text, "rtol       = 1e-3", "rtol       = 1e-13");
  text = replaced(text, "atol       = 1e-6", "atol       = 1e-300");
  text = replaced(text, "omega  = 0.6283185307179586", "omega  = 0.0");
  text = replaced(text, "lambda         = [5.0, 5.0]\nswitching      = \"saturation\"",
                  "lambda         = [1e-6, 1e-6]\nswitching      = \"sign\"");
  text = replaced(text, "dq = [0.0, 0.0]", "dq = [1.0, 1.0]");
  const CliResult r = run(text);
  EXPECT_EQ(r.status, kExitRunFailed) << r.output;
  EXPECT_CONTAINS(r.output, "step size underflow");
  const double t = time_and_state_in(r.output);
  EXPECT_GT(t, 0.01);
  EXPECT_LT(t, 0.2);
  expect_nothing_left();
}

TEST_F(RunFailureTest, LegLeavingItsWorkspaceNamesTheLegJointTimeAndValue) {
  const CliResult r = run(diverging_rk4());
  EXPECT_EQ(r.status, kExitRunFailed) << r.output;
  static const std::regex pattern(
      R"(the (master|slave) leg left its workspace \(the run diverged\): joint ([12])('s speed dq[12] = ([-+0-9.e]+) rad/s is beyond 10000 rad/s| is ([0-9.e+]+) rad from its reference \(e[ms][12] = [-+0-9.e]+ rad\), beyond 100 rad) at t = )");
  std::smatch match;
  ASSERT_TRUE(std::regex_search(r.output, match, pattern)) << r.output;
  const double value = std::stod(match[4].matched ? match[4].str() : match[5].str());
  EXPECT_GT(std::abs(value), match[4].matched ? 1e4 : 100.0);
  const double t = time_and_state_in(r.output);
  EXPECT_GT(t, 0.0);
  EXPECT_LE(t, 1.0);
  expect_nothing_left();
}

TEST_F(RunFailureTest, StartOutsideTheWorkspaceIsBadInputNamingTheKey) {
  const CliResult r = run(replaced(paper_with_duration("1.0"), "dq = [0.0, 0.0]", "dq = [0.0, 2e4]"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_CONTAINS(r.output, "master.initial.dq[1]: got 20000, expected a speed within +-10000 rad/s");
}

TEST_F(RunFailureTest, OutputFolderThatCannotBeWrittenIsAnError) {
  // A folder that exists but takes no file: for root (who passes permission bits) a folder
  // of /proc, otherwise one without write permission.
  fs::path folder = "/proc/self";
  if (::geteuid() != 0) {
    folder = dir_ / "read-only";
    fs::create_directories(folder);
    fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec);
  }
  const CliResult r =
      legsync("run --no-figures " + quote(scenario(paper_with_duration("0.1"))) + " --out " + quote(folder));
  if (::geteuid() != 0) fs::permissions(folder, fs::perms::owner_all);
  EXPECT_EQ(r.status, kExitRunFailed) << r.output;
  EXPECT_CONTAINS(r.output, "the output folder " + folder.string() + " cannot be written");
  EXPECT_FALSE(fs::exists(folder / "timeseries.csv"));
}

TEST_F(RunFailureTest, FullDiskFailsClearlyAndLeavesNoResult) {
  // 3 s of the paper: 3001 rows, about 1.2 MB of timeseries.csv, its later half formatted on a
  // second thread (from 2048 rows). Files may hold 64 kB (the disk is full in the first half's
  // writes, while the second thread formats) or 900 kB (full in the later half's write).
  const fs::path file = scenario(paper_with_duration("3.0"));
  for (const std::size_t limit : {std::size_t{64} * 1024, std::size_t{900} * 1024}) {
    SCOPED_TRACE("file size limit " + std::to_string(limit));
    const CliResult r = legsync_with_file_size_limit(
        {"run", "--no-figures", file.string(), "--out", (dir_ / "out").string()}, limit);
    EXPECT_EQ(r.status, kExitRunFailed) << r.output;
    EXPECT_CONTAINS(r.output, "cannot write the results");
    EXPECT_CONTAINS(r.output, (dir_ / "out" / "timeseries.csv").string() + ": File too large");
    EXPECT_CONTAINS(r.output, std::to_string(limit) + " of ");
    expect_nothing_left();
  }
  // With room for the files the same run succeeds: the limit was the only cause.
  const CliResult ok = legsync_with_file_size_limit(
      {"run", "--no-figures", file.string(), "--out", (dir_ / "out").string()}, 16 * 1024 * 1024);
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "summary.json"));
  EXPECT_EQ(read_csv_table(dir_ / "out" / "timeseries.csv").rows(), 3001u);
}

TEST_F(RunFailureTest, FullDiskWritingTheNpyFailsClearlyAndLeavesNoResult) {
  // 1001 records of 216 bytes: about 216 kB of timeseries.npy; files may hold 64 kB.
  const fs::path file = scenario(paper_with_duration("1.0"));
  const CliResult r = legsync_with_file_size_limit(
      {"run", "--no-figures", "--timeseries", "npy", file.string(), "--out", (dir_ / "out").string()},
      64 * 1024);
  EXPECT_EQ(r.status, kExitRunFailed) << r.output;
  EXPECT_CONTAINS(r.output, "cannot write the results");
  EXPECT_CONTAINS(r.output, (dir_ / "out" / "timeseries.npy").string() + ": File too large");
  expect_nothing_left();
}

}  // namespace
}  // namespace legsync
