// The legsync command line, run as a separate process (LEGSYNC_CLI): exit codes (0 success,
// 2 bad input, 1 a failed run), messages that name the scenario key at fault, and the
// result files of SCENARIO.md ("A run that fails leaves no file that looks complete").
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "../common/npy.hpp"
#include "cli_runner.hpp"
#include "legsync/io/scenario_reader.hpp"
#include "legsync/io/summary_json.hpp"

namespace legsync {
namespace {

namespace fs = std::filesystem;
using namespace cli_test;

constexpr int kExitSuccess = 0;
constexpr int kExitRunFailed = 1;
constexpr int kExitBadInput = 2;

/// The columns SCENARIO.md requires, in its order.
constexpr const char* kTimeseriesHeader =
    "t,qd1,qd2,qm1,qm2,dqm1,dqm2,qs1,qs2,dqs1,dqs2,tau_m1,tau_m2,tau_s1,tau_s2,em1,em2,es1,es2,xd,yd,xm,ym,"
    "xs,"
    "ys,qrs1,qrs2";

/// The files a run writes (the figures are figure*.png).
bool is_result_file(const fs::path& file) {
  const std::string name = file.filename().string();
  return name == "timeseries.csv" || name == "timeseries.npy" || name == "summary.json" ||
         (name.starts_with("figure") && file.extension() == ".png");
}

/// `text` with the first `from` replaced by `to`; throws when `from` is absent, so a
/// mutation can never silently not happen (in a test, the exception fails it).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("\"" + from + "\" is not in the scenario");
  return text.replace(at, from.size(), to);
}

const std::string kPaper(paper_scenario_text());

/// The paper scenario cut to `duration` seconds (so CLI tests run in milliseconds).
std::string paper_with_duration(const std::string& duration) {
  return replaced(kPaper, "duration   = 15.0", "duration   = " + duration);
}

/// A 1 s rk4 run with a step far beyond RK4's stability limit for the slave's stiff
/// saturated loop (gain 1218 N m over a 0.05 rad/s boundary layer): the state overflows.
std::string diverging_rk4() {
  std::string text = paper_with_duration("1.0");
  text = replaced(text, "integrator = \"dopri5\"", "integrator = \"rk4\"\nstep = 0.05");
  text = replaced(text, "rtol       = 1e-3\n", "");
  text = replaced(text, "atol       = 1e-6\n", "");
  return replaced(text, "max_step   = 0.01\n", "");
}

/// A fresh folder per test, removed afterwards.
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "-" + info->name();
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    dir_ = fs::temp_directory_path() / ("legsync-cli-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  /// Writes a scenario file in the test's folder and returns its path.
  fs::path scenario(const std::string& text, const std::string& name = "scenario.toml") {
    const fs::path file = dir_ / name;
    write_text(file, text);
    return file;
  }

  /// The result files in `folder`.
  static std::vector<std::string> results_in(const fs::path& folder) {
    std::vector<std::string> found;
    if (!fs::is_directory(folder)) return found;
    for (const auto& entry : fs::directory_iterator(folder)) {
      if (is_result_file(entry.path())) found.push_back(entry.path().filename().string());
    }
    return found;
  }

  /// Everything in `folder`, for messages and "nothing was left" checks.
  static std::vector<std::string> everything_in(const fs::path& folder) {
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(folder))
      found.push_back(entry.path().filename().string());
    return found;
  }

  fs::path dir_;
};

std::string join(const std::vector<std::string>& names) {
  std::string text;
  for (const auto& n : names) text += (text.empty() ? "" : ", ") + n;
  return text;
}

// ---------------------------------------------------------------------------------------
// Help, version, the embedded scenario.
// ---------------------------------------------------------------------------------------
TEST_F(CliTest, HelpListsTheCommands) {
  const CliResult r = legsync("--help");
  EXPECT_EQ(r.status, kExitSuccess) << r.output;
  for (const char* command : {"run", "check", "scenario", "--version"}) EXPECT_CONTAINS(r.output, command);
}

TEST_F(CliTest, RunHelpListsItsOptions) {
  const CliResult r = legsync("run --help");
  EXPECT_EQ(r.status, kExitSuccess) << r.output;
  for (const char* option :
       {"--out", "--no-figures", "--rtol", "--atol", "--max-step", "--step", "--quiet", "--timeseries"}) {
    EXPECT_CONTAINS(r.output, option);
  }
}

TEST_F(CliTest, CheckHelpListsItsOptions) {
  const CliResult r = legsync("check --help");
  EXPECT_EQ(r.status, kExitSuccess) << r.output;
  EXPECT_CONTAINS(r.output, "--along-run");
}

TEST_F(CliTest, ScenarioHelpNamesThePaperScenario) {
  const CliResult r = legsync("scenario --help");
  EXPECT_EQ(r.status, kExitSuccess) << r.output;
  EXPECT_CONTAINS(r.output, "paper");
}

TEST_F(CliTest, VersionPrintsTheLibraryVersion) {
  const CliResult r = legsync("--version");
  EXPECT_EQ(r.status, kExitSuccess) << r.output;
  EXPECT_EQ(r.output, std::string("legsync ") + version() + "\n");
}

TEST_F(CliTest, NoCommandOrAnUnknownOneIsBadInput) {
  EXPECT_EQ(legsync("").status, kExitBadInput);
  EXPECT_EQ(legsync("fly").status, kExitBadInput);
  const CliResult r = legsync("run --bogus");
  EXPECT_EQ(r.status, kExitBadInput) << r.output;
  EXPECT_CONTAINS(r.output, "--bogus");
}

TEST_F(CliTest, ScenarioPaperPrintsTheShippedFile) {
  // stdout only: the text must be a clean file to redirect and edit.
  const CliResult r = legsync("scenario paper", /*with_stderr=*/false);
  EXPECT_EQ(r.status, kExitSuccess);
  EXPECT_EQ(r.output, read_text(LEGSYNC_TEST_DATA "/../../scenarios/paper.toml"));
  EXPECT_EQ(parse_scenario(r.output).name, "paper-circle");
}

TEST_F(CliTest, ScenarioUnknownNameIsBadInput) {
  const CliResult r = legsync("scenario walking");
  EXPECT_EQ(r.status, kExitBadInput) << r.output;
  EXPECT_CONTAINS(r.output, "paper");  // says what is known
}

// ---------------------------------------------------------------------------------------
// check
// ---------------------------------------------------------------------------------------
TEST_F(CliTest, CheckPaperPrintsBaseParametersAndEq28Gains) {
  for (const std::string& args : {std::string("check"), "check " + quote(scenario(kPaper))}) {
    SCOPED_TRACE(args);
    const CliResult r = legsync(args);
    EXPECT_EQ(r.status, kExitSuccess) << r.output;
    EXPECT_CONTAINS(r.output, "paper-circle");
    EXPECT_CONTAINS(r.output, "valid");
    // Base parameters of MODEL.md: master p = [6.7333, 3.4, 3, 0], slave [14.05, 6.71, 6.28, 0].
    EXPECT_CONTAINS(r.output, "alpha 6.73333, beta 3.4, epsilon 3, eta 0");
    EXPECT_CONTAINS(r.output, "alpha 14.0471, beta 6.71083, epsilon 6.2775, eta 0");
    EXPECT_CONTAINS(r.output, "rho2 9.81");
    EXPECT_CONTAINS(r.output, "rho2 10.9");  // g / 0.9
    EXPECT_CONTAINS(r.output, "eq. 28 gains");
    EXPECT_CONTAINS(r.output, "k = [");
  }
}

TEST_F(CliTest, CheckAlongRunAddsTheClosedLoopGains) {
  const CliResult r = legsync("check --along-run " + quote(scenario(paper_with_duration("0.5"))));
  EXPECT_EQ(r.status, kExitSuccess) << r.output;
  EXPECT_CONTAINS(r.output, "closed-loop run");
}

TEST_F(CliTest, CheckWarnsWhenPbarDoesNotBoundP) {
  // The paper's printed pbar_s (MODEL.md erratum 6) is accepted, with a warning.
  const std::string text =
      replaced(kPaper, "k              = [1218.36, 150.44]",
               "k              = [1218.36, 150.44]\npbar = [6.2, 3.06, 2.6, 0.0]\nxi = 0.1");
  const CliResult r = legsync("check " + quote(scenario(text)));
  EXPECT_EQ(r.status, kExitSuccess) << r.output;
  EXPECT_CONTAINS(r.output, "erratum 6");
}

// ---------------------------------------------------------------------------------------
// Bad input: exit 2 before anything runs, naming the key; `run` writes nothing.
// ---------------------------------------------------------------------------------------
struct BadScenario {
  std::string name;
  std::string text;
  std::vector<std::string> mentions;  ///< what the message must name: the key, the line, ...
};

void PrintTo(const BadScenario& bad, std::ostream* out) { *out << bad.name; }

class CliBadScenarioTest : public CliTest, public ::testing::WithParamInterface<BadScenario> {};

TEST_P(CliBadScenarioTest, CheckAndRunRefuseItNamingTheKey) {
  const BadScenario& bad = GetParam();
  const fs::path file = scenario(bad.text);
  const fs::path out = dir_ / "out";
  {
    const CliResult r = legsync("check " + quote(file));
    EXPECT_EQ(r.status, kExitBadInput) << r.output;
    for (const std::string& part : bad.mentions) EXPECT_CONTAINS(r.output, part);
  }
  {
    const CliResult r = legsync("run " + quote(file) + " --no-figures --out " + quote(out));
    EXPECT_EQ(r.status, kExitBadInput) << r.output;
    for (const std::string& part : bad.mentions) EXPECT_CONTAINS(r.output, part);
    EXPECT_TRUE(results_in(out).empty()) << join(results_in(out));
  }
}

std::vector<BadScenario> bad_scenarios() {
  const std::string duration_line = "duration   = 15.0";
  const auto line = 1 + std::count(kPaper.begin(), kPaper.begin() + kPaper.find(duration_line), '\n');
  return {
      {"UnknownKey",
       replaced(kPaper, "[simulation]", "[simulation]\nmethod = \"rk45\""),
       {"simulation.method", "unknown key"}},
      {"MissingKey",
       replaced(kPaper, "k              = [127.25, 42.67]\n", ""),
       {"master.controller.k", "missing"}},
      {"BadValue", replaced(kPaper, "radius = 0.4", "radius = -0.4"), {"trajectory.radius", "> 0"}},
      {"NonFinite", replaced(kPaper, "me = 7.75", "me = nan"), {"slave.leg.me", "finite"}},
      {"NotInList", replaced(kPaper, "mode = \"phase\"", "mode = \"sideways\""), {"sync.mode", "anti-phase"}},
      {"UnreachablePath",
       replaced(kPaper, "radius = 0.4", "radius = 2.0"),
       {"trajectory: ", "t = 0 s", "(2.5, -1)"}},
      {"NotToml",
       replaced(kPaper, duration_line, "duration   = = 15.0"),
       {":" + std::to_string(line) + ":", "TOML"}},
  };
}

std::string bad_scenario_name(const ::testing::TestParamInfo<BadScenario>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(Refusals, CliBadScenarioTest, ::testing::ValuesIn(bad_scenarios()),
                         bad_scenario_name);

TEST_F(CliTest, MissingScenarioFileIsBadInput) {
  const fs::path missing = dir_ / "no-such.toml";
  const fs::path out = dir_ / "out";
  for (const std::string& args :
       {"check " + quote(missing), "run " + quote(missing) + " --out " + quote(out)}) {
    SCOPED_TRACE(args);
    const CliResult r = legsync(args);
    EXPECT_EQ(r.status, kExitBadInput) << r.output;
    EXPECT_CONTAINS(r.output, missing.string());
  }
  EXPECT_FALSE(fs::exists(out));  // refused before the output folder is touched
}

TEST_F(CliTest, BadOptionValuesAreBadInputNamingTheKey) {
  const fs::path out = dir_ / "out";
  const std::string run = "run --no-figures --out " + quote(out) + " ";
  {
    // Not a number: refused by the option parser, which names the option.
    const CliResult r = legsync(run + "--rtol abc");
    EXPECT_EQ(r.status, kExitBadInput) << r.output;
    EXPECT_CONTAINS(r.output, "rtol");
    EXPECT_CONTAINS(r.output, "abc");
  }
  {
    // A number out of range: refused like the same value in the file, by its key.
    const CliResult r = legsync(run + "--rtol -1");
    EXPECT_EQ(r.status, kExitBadInput) << r.output;
    EXPECT_CONTAINS(r.output, "simulation.rtol");
  }
  {
    const CliResult r = legsync(run + "--atol=0");
    EXPECT_EQ(r.status, kExitBadInput) << r.output;
    EXPECT_CONTAINS(r.output, "simulation.atol");
  }
  {
    const CliResult r = legsync(run + "--max-step nan");
    EXPECT_EQ(r.status, kExitBadInput) << r.output;
    EXPECT_CONTAINS(r.output, "simulation.max_step");
  }
  {
    const CliResult r = legsync(run + "--step 0 " + quote(scenario(diverging_rk4())));
    EXPECT_EQ(r.status, kExitBadInput) << r.output;
    EXPECT_CONTAINS(r.output, "simulation.step");
  }
  {
    const CliResult r = legsync(run + "--timeseries parquet");
    EXPECT_EQ(r.status, kExitBadInput) << r.output;
    EXPECT_CONTAINS(r.output, "--timeseries");
    EXPECT_CONTAINS(r.output, "parquet");
  }
  EXPECT_FALSE(fs::exists(out));
}

// ---------------------------------------------------------------------------------------
// run
// ---------------------------------------------------------------------------------------
std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, separator)) fields.push_back(field);
  return fields;
}

/// The rows of timeseries.csv as numbers (the header checked separately).
std::vector<std::vector<double>> csv_rows(const std::string& text, std::string& header) {
  std::istringstream in(text);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<double> row;
    for (const std::string& field : split(line, ',')) row.push_back(std::stod(field));
    rows.push_back(row);
  }
  return rows;
}

void expect_pair(const nlohmann::json& summary, const char* key, bool nulls_allowed) {
  SCOPED_TRACE(key);
  ASSERT_TRUE(summary.contains(key));
  const nlohmann::json& value = summary[key];
  ASSERT_TRUE(value.is_array());
  ASSERT_EQ(value.size(), 2u);
  for (const auto& v : value) EXPECT_TRUE(v.is_number() || (nulls_allowed && v.is_null())) << v;
}

TEST_F(CliTest, RunWritesTheTimeseriesAndTheSummary) {
  const fs::path out = dir_ / "nested" / "out";  // created, parents included
  const CliResult r =
      legsync("run " + quote(scenario(paper_with_duration("1.0"))) + " --no-figures --out " + quote(out));
  ASSERT_EQ(r.status, kExitSuccess) << r.output;

  std::string header;
  const auto rows = csv_rows(read_text(out / "timeseries.csv"), header);
  EXPECT_EQ(header, kTimeseriesHeader);
  // One row every output_dt = 1 ms from 0 to 1 s inclusive, the last at 1 s exactly.
  ASSERT_EQ(rows.size(), 1001u);
  const std::size_t columns = split(kTimeseriesHeader, ',').size();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), columns) << "row " << k;
    EXPECT_NEAR(rows[k][0], 0.001 * static_cast<double>(k), 1e-12) << "row " << k;
    for (double v : rows[k]) ASSERT_TRUE(std::isfinite(v)) << "row " << k;
  }
  EXPECT_EQ(rows.front()[0], 0.0);
  EXPECT_EQ(rows.back()[0], 1.0);
  // The first row is the initial state: q_m(0) = [-pi/2, pi/2] (columns qm1, qm2).
  EXPECT_NEAR(rows.front()[3], -std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(rows.front()[4], std::numbers::pi / 2, 1e-15);

  const nlohmann::json summary = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_EQ(summary.at("name"), "paper-circle");
  expect_pair(summary, "sync_time", true);
  expect_pair(summary, "tracking_time", true);
  for (const char* key : {"rms_es", "rms_em", "max_abs_tau_m", "max_abs_tau_s"})
    expect_pair(summary, key, false);
  ASSERT_TRUE(summary.contains("steps"));
  ASSERT_TRUE(summary.contains("rhs_evaluations"));
  ASSERT_TRUE(summary.contains("wall_time_s"));
  EXPECT_TRUE(summary["steps"].is_number_integer());
  EXPECT_GT(summary["steps"].get<long>(), 0);
  // Each step evaluates the right-hand side at least once.
  EXPECT_GE(summary["rhs_evaluations"].get<long>(), summary["steps"].get<long>());
  EXPECT_GE(summary["wall_time_s"].get<double>(), 0.0);
  // With saturation |tau_n| <= k_n, reached at t = 0 where both legs start outside the layer.
  EXPECT_EQ(summary["max_abs_tau_m"][0].get<double>(), 127.25);
  EXPECT_EQ(summary["max_abs_tau_m"][1].get<double>(), 42.67);
  EXPECT_EQ(summary["max_abs_tau_s"][0].get<double>(), 1218.36);

  EXPECT_TRUE(results_in(out).size() == 2u) << join(results_in(out));  // --no-figures
}

TEST_F(CliTest, TimeseriesOptionChoosesTheFilesAndRemovesTheOtherOnesOldCopy) {
  const fs::path out = dir_ / "out";
  const std::string run = "run --no-figures " + quote(scenario(paper_with_duration("0.2"))) + " --out " +
                          quote(out) + " --timeseries ";
  // both: the same rows, the .npy holding the CSV's numbers (tests/io and tests/python check
  // every value; here the row count and the first row's q_m(0)).
  CliResult r = legsync(run + "both");
  ASSERT_EQ(r.status, kExitSuccess) << r.output;
  EXPECT_CONTAINS(r.output, "timeseries.npy");
  const std::string npy = read_text(out / "timeseries.npy");
  const std::size_t header = test::npy_data_offset(npy);
  ASSERT_EQ(npy.size(), header + 201 * 27 * sizeof(double));
  double qm1 = 0.0;
  std::memcpy(&qm1, npy.data() + header + 3 * sizeof(double), sizeof qm1);
  EXPECT_EQ(qm1, -std::numbers::pi / 2);
  EXPECT_EQ(results_in(out).size(), 3u) << join(results_in(out));
  // npy: the CSV of the run before is removed, not left to pass for this run's.
  r = legsync(run + "npy");
  ASSERT_EQ(r.status, kExitSuccess) << r.output;
  EXPECT_FALSE(fs::exists(out / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(out / "timeseries.npy"));
  EXPECT_EQ(read_text(out / "timeseries.npy"), npy) << "the same scenario gives the same file";
  // csv (the default): and the other way round.
  r = legsync("run --no-figures " + quote(scenario(paper_with_duration("0.2"))) + " --out " + quote(out));
  ASSERT_EQ(r.status, kExitSuccess) << r.output;
  EXPECT_TRUE(fs::exists(out / "timeseries.csv"));
  EXPECT_FALSE(fs::exists(out / "timeseries.npy"));
}

TEST_F(CliTest, LastRowIsAtTheDurationEvenWhenOutputDtDoesNotDivideIt) {
  const fs::path out = dir_ / "out";
  const CliResult r = legsync("run -q --no-figures " + quote(scenario(paper_with_duration("0.0255"))) +
                              " --out " + quote(out));
  ASSERT_EQ(r.status, kExitSuccess) << r.output;
  std::string header;
  const auto rows = csv_rows(read_text(out / "timeseries.csv"), header);
  ASSERT_EQ(rows.size(), 27u);  // 0, 0.001, ..., 0.025, 0.0255
  EXPECT_NEAR(rows[25][0], 0.025, 1e-12);
  EXPECT_EQ(rows.back()[0], 0.0255);
}

TEST_F(CliTest, QuietRunPrintsNothing) {
  const fs::path out = dir_ / "out";
  const CliResult r =
      legsync("run -q --no-figures " + quote(scenario(paper_with_duration("0.1"))) + " --out " + quote(out));
  EXPECT_EQ(r.status, kExitSuccess) << r.output;
  EXPECT_EQ(r.output, "");
  EXPECT_TRUE(fs::exists(out / "summary.json"));
}

TEST_F(CliTest, RunWithFiguresWritesThreePngs) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path out = dir_ / "out";
  const CliResult r =
      legsync("run -q " + quote(scenario(paper_with_duration("0.2"))) + " --out " + quote(out));
  ASSERT_EQ(r.status, kExitSuccess) << r.output;
  int figures = 0;
  for (const std::string& name : results_in(out)) {
    if (!name.starts_with("figure")) continue;
    ++figures;
    EXPECT_EQ(read_text(out / name).substr(0, 8), "\x89PNG\r\n\x1a\n") << name;
  }
  EXPECT_EQ(figures, 3) << join(results_in(out));
}

TEST_F(CliTest, FailedRunExitsOneAndLeavesNoResultsBehind) {
  // First a successful run, so the folder holds results that could pass for the new run's...
  const fs::path out = dir_ / "out";
  ASSERT_EQ(legsync("run -q --no-figures " + quote(scenario(paper_with_duration("0.1"), "ok.toml")) +
                    " --out " + quote(out))
                .status,
            kExitSuccess);
  ASSERT_TRUE(fs::exists(out / "timeseries.csv"));
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  // ... and figures of an even older run.
  for (const char* name : {"figure3_legs.png", "figure4_joints.png", "figure5_torques.png"}) {
    write_text(out / name, "old");
  }

  // Then a run that diverges: rk4 with a step far beyond its stability limit.
  const CliResult r =
      legsync("run --no-figures " + quote(scenario(diverging_rk4())) + " --out " + quote(out));
  EXPECT_EQ(r.status, kExitRunFailed) << r.output;
  EXPECT_CONTAINS(r.output, "failed");
  EXPECT_CONTAINS(r.output, "left its workspace");  // it failed because the state blew up, as intended
  EXPECT_TRUE(results_in(out).empty()) << join(results_in(out));
  EXPECT_TRUE(everything_in(out).empty()) << "left behind: " << join(everything_in(out));
}

TEST_F(CliTest, OutputFolderThatCannotBeCreatedIsAnErrorAndWritesNothing) {
  const fs::path file = dir_ / "a-file";
  write_text(file, "not a folder");
  const fs::path ok = scenario(paper_with_duration("0.1"));
  for (const fs::path& out : {file / "out", file}) {
    SCOPED_TRACE(out.string());
    const CliResult r = legsync("run --no-figures " + quote(ok) + " --out " + quote(out));
    EXPECT_NE(r.status, kExitSuccess) << r.output;
    EXPECT_CONTAINS(r.output, "output folder");
    EXPECT_CONTAINS(r.output, out.string());
  }
  EXPECT_TRUE(fs::is_regular_file(file));
  EXPECT_EQ(read_text(file), "not a folder");
  // Nothing but the file and the scenario in the test's folder.
  EXPECT_EQ(everything_in(dir_).size(), 2u) << join(everything_in(dir_));
}

}  // namespace
}  // namespace legsync
