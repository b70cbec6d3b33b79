// `legsync bench` runs and prints a row for every method on every scenario, with no failure.
// A smoke test only: it asserts nothing about the timings (docs/performance.md has them).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace legsync {
namespace {

#ifndef LEGSYNC_HAVE_BENCH
#define LEGSYNC_HAVE_BENCH 0
#endif

struct Output {
  int status = -1;
  std::string text;
};

/// `legsync ARGS`, its stdout (stderr, the progress, is dropped).
Output legsync_bench(const std::string& args) {
  const std::string command = std::string("'") + LEGSYNC_CLI + "' bench " + args + " 2>/dev/null";
  Output out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.text.append(buffer, n);
  const int raw = ::pclose(pipe);
  out.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return out;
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
  const Output out = legsync_bench("--repetitions 1");
  ASSERT_EQ(out.status, 0) << out.text;
  EXPECT_NE(out.text.find("legsync bench: legsync bench --repetitions 1"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("machine: "), std::string::npos) << out.text;
  EXPECT_EQ(out.text.find("FAILED"), std::string::npos) << out.text;
  const char* const methods[] = {"legsync dopri5", "legsync rk4", "legsync rosenbrock23", "odeint dopri5",
                                 "cvode adams",    "cvode bdf",   "cvode bdf dq-jac"};
  for (const char* scenario : {"paper", "paper-antiphase"}) {
    const std::vector<std::string> rows = section(out.text, scenario);
    ASSERT_FALSE(rows.empty()) << "no table for " << scenario << ":\n" << out.text;
    for (const char* method : methods) {
      bool found = false;
      for (const std::string& row : rows) found |= row.rfind(std::string("  ") + method + " ", 0) == 0;
      EXPECT_TRUE(found) << method << " is missing from " << scenario << "'s table:\n" << out.text;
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
}

TEST(BenchCommand, RefusesBadOptions) {
  if (!LEGSYNC_HAVE_BENCH) GTEST_SKIP() << "built without bench/ (LEGSYNC_BUILD_BENCH=OFF)";
  EXPECT_EQ(legsync_bench("--repetitions 0").status, 2);
  EXPECT_EQ(legsync_bench("--scenario nowhere").status, 2);
}

}  // namespace
}  // namespace legsync
