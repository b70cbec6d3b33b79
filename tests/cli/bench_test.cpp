// `legsync bench` runs and prints a row for every method on every scenario, with no failure.
// A smoke test only: it asserts nothing about the timings (docs/performance.md has them).
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace legsync {
namespace {

#ifndef LEGSYNC_HAVE_BENCH
#define LEGSYNC_HAVE_BENCH 0
#endif

/// `legsync bench ARGS`, its stdout (stderr, the progress, is dropped).
cli_test::CliResult legsync_bench(const std::string& args) {
  return cli_test::legsync("bench " + args + " 2>/dev/null", /*with_stderr=*/false);
}

/// The table rows of one scenario's section ("NAME: ..." up to the next blank line).
std::vector<std::string> section(const std::string& text, const std::string& scenario) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(scenario + ": ", 0) == 0) {
      inside = true;
    } else if (inside && line.empty()) {
      break;
    } else if (inside) {
      lines.push_back(line);
    }
  }
  return lines;
}

TEST(BenchCommand, PrintsEveryMethodOnEveryScenario) {
  if (!LEGSYNC_HAVE_BENCH) GTEST_SKIP() << "built without bench/ (LEGSYNC_BUILD_BENCH=OFF)";
  const cli_test::CliResult out = legsync_bench("--repetitions 1");
  ASSERT_EQ(out.status, 0) << out.output;
  EXPECT_NE(out.output.find("legsync bench: legsync bench --repetitions 1"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("machine: "), std::string::npos) << out.output;
  EXPECT_EQ(out.output.find("FAILED"), std::string::npos) << out.output;
  const char* const methods[] = {"legsync dopri5", "legsync rk4",    "legsync rosenbrock23",
                                 "legsync rodas4", "legsync rodas3", "odeint dopri5",
                                 "cvode adams",    "cvode bdf",      "cvode bdf dq-jac"};
  for (const char* scenario : {"paper", "paper-antiphase"}) {
    const std::vector<std::string> rows = section(out.output, scenario);
    ASSERT_FALSE(rows.empty()) << "no table for " << scenario << ":\n" << out.output;
    for (const char* method : methods) {
      bool found = false;
      for (const std::string& row : rows) found |= row.rfind(std::string("  ") + method + " ", 0) == 0;
      EXPECT_TRUE(found) << method << " is missing from " << scenario << "'s table:\n" << out.output;
    }
    // The baseline and both tolerance sets.
    bool baseline = false, tight = false;
    for (const std::string& row : rows) {
      baseline |= row.find("1 (base)") != std::string::npos;
      tight |= row.find("rtol 1e-8, atol 1e-10") != std::string::npos;
    }
    EXPECT_TRUE(baseline) << scenario;
    EXPECT_TRUE(tight) << scenario;
  }
  // The time series files' lines, once per scenario (paper, paper-antiphase, walking).
  for (const char* file : {"\n  timeseries.csv ", "\n  timeseries.npy "}) {
    std::size_t count = 0;
    for (std::size_t at = out.output.find(file); at != std::string::npos;
         at = out.output.find(file, at + 1)) {
      ++count;
    }
    EXPECT_EQ(count, 3u) << file << "\n" << out.output;
  }
}

TEST(BenchCommand, RefusesBadOptions) {
  if (!LEGSYNC_HAVE_BENCH) GTEST_SKIP() << "built without bench/ (LEGSYNC_BUILD_BENCH=OFF)";
  EXPECT_EQ(legsync_bench("--repetitions 0").status, 2);
  EXPECT_EQ(legsync_bench("--scenario nowhere").status, 2);
}

}  // namespace
}  // namespace legsync
