// Sweep specs (docs/sweeps.md): the grid's values and counts, the latin hypercube's strata and
// seeds, keys set in the base scenario (nested tables, array elements, integers), and every
// refusal naming its spec key before any case runs.
#include "legsync/sweep/sweep_spec.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "legsync/io/scenario_reader.hpp"
#include "legsync/sweep/sweep_cases.hpp"

namespace legsync {
namespace {

namespace fs = std::filesystem;

/// A spec on the paper scenario: `design` (the [design] table's body) and `parameters`.
std::string paper_spec(const std::string& design, const std::string& parameters,
                       const std::string& extra = "") {
  return "base = \"paper\"\n" + extra + "\n[design]\n" + design + "\n" + parameters;
}

SweepSpec parse(const std::string& text) { return parse_sweep_spec(text, "test/spec.toml"); }

/// The spec's refusal: its key and message.
SweepSpecError refusal(const std::string& text) {
  try {
    (void)parse(text);
  } catch (const SweepSpecError& error) {
    return error;
  }
  ADD_FAILURE() << "the spec was accepted:\n" << text;
  return SweepSpecError("", "");
}

#define EXPECT_REFUSED(text, expected_key, part)                   \
  do {                                                             \
    const SweepSpecError e = refusal(text);                        \
    EXPECT_EQ(e.key(), expected_key) << e.what();                  \
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) \
        << "\"" << (part) << "\" not in: " << e.what();            \
  } while (false)

// ---------------------------------------------------------------------------------------
// Grids.

TEST(SweepGrid, ListedValuesMakeEveryCombinationWithTheLastParameterFastest) {
  const SweepSpec spec =
      parse(paper_spec("type = \"grid\"",
                       "[[parameters]]\nkey = \"slave.leg.me\"\nvalues = [6.0, 7.75, 9.5]\n"
                       "[[parameters]]\nkey = \"slave.controller.boundary_layer\"\n"
                       "values = [0.02, 0.05]\n"));
  ASSERT_EQ(spec.parameters.size(), 2u);
  EXPECT_EQ(spec.parameters[0].base_value, 7.75);  // the paper's slave me
  EXPECT_EQ(spec.parameters[1].base_value, 0.05);
  const std::vector<SweepCase> cases = expand_cases(spec);
  ASSERT_EQ(cases.size(), 6u);
  const std::vector<std::vector<double>> expected = {{6.0, 0.02},  {6.0, 0.05}, {7.75, 0.02},
                                                     {7.75, 0.05}, {9.5, 0.02}, {9.5, 0.05}};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    EXPECT_EQ(cases[i].index, i);
    EXPECT_EQ(cases[i].values, expected[i]) << "case " << i;
  }
}

TEST(SweepGrid, CountsMultiply) {
  const SweepSpec spec = parse(
      paper_spec("type = \"grid\"",
                 "[[parameters]]\nkey = \"slave.leg.me\"\nstart = 5.0\nstop = 10.0\ncount = 4\n"
                 "[[parameters]]\nkey = \"slave.leg.Ie\"\nrelative = 0.2\ncount = 3\n"
                 "[[parameters]]\nkey = \"slave.controller.k[1]\"\nvalues = [100, 150, 200, 250, 300]\n"));
  const std::vector<SweepCase> cases = expand_cases(spec);
  ASSERT_EQ(cases.size(), 4u * 3u * 5u);
  // Case index = (i0 * 3 + i1) * 5 + i2.
  EXPECT_EQ(cases[(2 * 3 + 1) * 5 + 4].values,
            (std::vector<double>{spec.parameters[0].values[2], spec.parameters[1].values[1], 300.0}));
  // Every combination exactly once.
  std::set<std::vector<double>> distinct;
  for (const SweepCase& c : cases) distinct.insert(c.values);
  EXPECT_EQ(distinct.size(), cases.size());
}

TEST(SweepGrid, StartStopIsLinspaceWithExactEnds) {
  const SweepSpec spec = parse(paper_spec(
      "type = \"grid\"", "[[parameters]]\nkey = \"slave.leg.me\"\nstart = 5.0\nstop = 10.0\ncount = 6\n"));
  const std::vector<double>& v = spec.parameters[0].values;
  ASSERT_EQ(v.size(), 6u);
  for (std::size_t k = 0; k < v.size(); ++k) EXPECT_DOUBLE_EQ(v[k], 5.0 + static_cast<double>(k)) << k;
  EXPECT_EQ(v.front(), 5.0);
  EXPECT_EQ(v.back(), 10.0);
}

TEST(SweepGrid, LogSpacingGivesEqualRatios) {
  const SweepSpec spec = parse(paper_spec("type = \"grid\"",
                                          "[[parameters]]\nkey = \"slave.controller.boundary_layer\"\n"
                                          "start = 0.001\nstop = 1.0\ncount = 4\nspacing = \"log\"\n"));
  const std::vector<double>& v = spec.parameters[0].values;
  ASSERT_EQ(v.size(), 4u);
  const double decades[] = {0.001, 0.01, 0.1, 1.0};
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(v[k], decades[k], 1e-15 * decades[k] * 8) << k;
  EXPECT_EQ(v.front(), 0.001);
  EXPECT_EQ(v.back(), 1.0);
}

TEST(SweepGrid, RelativeRangeIsCentredOnTheBaseValueWhichItHoldsExactly) {
  // The paper's slave k[0] = 1218.36 N m, +-30 % in 5 values.
  const SweepSpec spec = parse(paper_spec(
      "type = \"grid\"", "[[parameters]]\nkey = \"slave.controller.k[0]\"\nrelative = 0.3\ncount = 5\n"));
  const std::vector<double>& v = spec.parameters[0].values;
  ASSERT_EQ(v.size(), 5u);
  const double base = 1218.36;
  EXPECT_EQ(spec.parameters[0].base_value, base);
  const double factors[] = {0.7, 0.85, 1.0, 1.15, 1.3};
  for (std::size_t k = 0; k < 5; ++k) EXPECT_NEAR(v[k], base * factors[k], 1e-12 * base) << k;
  EXPECT_EQ(v[2], base);  // bit for bit: the base case is the base scenario
}

TEST(SweepGrid, RelativeRangeUsesTheFixedValue) {
  const SweepSpec spec = parse(
      paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.leg.me\"\nrelative = 0.5\ncount = 3\n",
                 "[fixed]\n\"slave.leg.lce\" = 0.8\n"));
  EXPECT_EQ(spec.parameters[0].values, (std::vector<double>{7.75 * 0.5, 7.75, 7.75 * 1.5}));
}

// ---------------------------------------------------------------------------------------
// Latin hypercubes.

SweepSpec lhs_spec(std::size_t samples, std::uint64_t seed) {
  return parse(paper_spec(
      "type = \"latin-hypercube\"\nsamples = " + std::to_string(samples) + "\nseed = " + std::to_string(seed),
      "[[parameters]]\nkey = \"slave.leg.me\"\nmin = 5.0\nmax = 10.0\n"
      "[[parameters]]\nkey = \"slave.controller.boundary_layer\"\nmin = 0.001\nmax = 1.0\n"
      "spacing = \"log\"\n"
      "[[parameters]]\nkey = \"slave.controller.k[0]\"\nrelative = 0.3\n"));
}

/// The stratum of each case's value of parameter j: which of the N equal parts of [min, max]
/// (of [log min, log max] when logarithmic) it falls in.
std::vector<std::size_t> strata(const SweepSpec& spec, const std::vector<SweepCase>& cases, std::size_t j) {
  const SweepParameter& p = spec.parameters[j];
  const bool log = p.spacing == Spacing::logarithmic;
  const double low = log ? std::log(p.min) : p.min, high = log ? std::log(p.max) : p.max;
  std::vector<std::size_t> s;
  for (const SweepCase& c : cases) {
    const double x = log ? std::log(c.values[j]) : c.values[j];
    EXPECT_GE(x, low - 1e-12 * std::abs(low));
    EXPECT_LT(x, high + 1e-12 * std::abs(high));
    const double f = (x - low) / (high - low) * static_cast<double>(cases.size());
    s.push_back(
        static_cast<std::size_t>(std::clamp(std::floor(f), 0.0, static_cast<double>(cases.size() - 1))));
  }
  return s;
}

TEST(SweepLatinHypercube, EachParametersStrataAreEachHitExactlyOnce) {
  for (const std::size_t n : {1u, 2u, 7u, 50u, 333u}) {
    const SweepSpec spec = lhs_spec(n, 12345);
    const std::vector<SweepCase> cases = expand_cases(spec);
    ASSERT_EQ(cases.size(), n);
    for (std::size_t j = 0; j < spec.parameters.size(); ++j) {
      std::vector<std::size_t> s = strata(spec, cases, j);
      std::sort(s.begin(), s.end());
      std::vector<std::size_t> every(n);
      std::iota(every.begin(), every.end(), std::size_t{0});
      EXPECT_EQ(s, every) << "parameter " << spec.parameters[j].key << ", " << n << " samples";
    }
  }
}

TEST(SweepLatinHypercube, RelativeRangeIsAroundTheBaseValue) {
  const SweepSpec spec = lhs_spec(10, 1);
  EXPECT_DOUBLE_EQ(spec.parameters[2].min, 1218.36 * 0.7);
  EXPECT_DOUBLE_EQ(spec.parameters[2].max, 1218.36 * 1.3);
}

TEST(SweepLatinHypercube, SampleMeanIsWithinHalfAStratumOfTheRangesMiddle) {
  // With one value in each of N strata of width w = (max - min) / N, the sample mean is
  // (min + w/2 + ... ) + the mean of N offsets in [-w/2, w/2): within w/2 of the middle.
  const std::size_t n = 400;
  const SweepSpec spec = lhs_spec(n, 99);
  const std::vector<SweepCase> cases = expand_cases(spec);
  double mean = 0.0;
  for (const SweepCase& c : cases) mean += c.values[0] / static_cast<double>(n);
  EXPECT_NEAR(mean, 7.5, 5.0 / static_cast<double>(n) / 2.0);
}

TEST(SweepLatinHypercube, SameSeedSameCasesAnotherSeedOthers) {
  const std::vector<SweepCase> a = expand_cases(lhs_spec(40, 7));
  const std::vector<SweepCase> b = expand_cases(lhs_spec(40, 7));
  const std::vector<SweepCase> c = expand_cases(lhs_spec(40, 8));
  ASSERT_EQ(a.size(), b.size());
  std::size_t same_as_c = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].values, b[i].values) << "case " << i;
    same_as_c += a[i].values == c[i].values ? 1 : 0;
  }
  EXPECT_EQ(same_as_c, 0u);
  // The permutations differ too, not only the places inside the strata.
  EXPECT_NE(strata(lhs_spec(40, 7), a, 0), strata(lhs_spec(40, 8), c, 0));
}

TEST(SweepLatinHypercube, ParametersAreNotInLockStep) {
  // Independent permutations: the strata of two parameters are not the same order (for 50
  // samples the chance that two random permutations agree is 1/50!).
  const SweepSpec spec = lhs_spec(50, 3);
  const std::vector<SweepCase> cases = expand_cases(spec);
  EXPECT_NE(strata(spec, cases, 0), strata(spec, cases, 1));
  EXPECT_NE(strata(spec, cases, 1), strata(spec, cases, 2));
}

// ---------------------------------------------------------------------------------------
// Setting keys of the base scenario.

TEST(SweepCaseScenario, SetsNestedAndArrayKeysAndNothingElse) {
  const SweepSpec spec =
      parse(paper_spec("type = \"grid\"",
                       "[[parameters]]\nkey = \"slave.leg.me\"\nvalues = [8.5]\n"
                       "[[parameters]]\nkey = \"slave.controller.k[0]\"\nvalues = [1000.0]\n"
                       "[[parameters]]\nkey = \"master.initial.q[1]\"\nvalues = [1.5]\n"
                       "[[parameters]]\nkey = \"trajectory.center[0]\"\nvalues = [0.45]\n",
                       "[fixed]\nsimulation.duration = 2.5\nsimulation.integrator = "
                       "\"rosenbrock23\"\n\"slave.controller.lambda\" = "
                       "[4.0, 6.0]\n"));
  const std::vector<SweepCase> cases = expand_cases(spec);
  ASSERT_EQ(cases.size(), 1u);
  const Scenario s = case_scenario(spec, cases[0]);
  const Scenario paper = paper_scenario();
  EXPECT_EQ(s.slave.leg.physical()->me, 8.5);
  EXPECT_EQ(s.slave.controller.k[0], 1000.0);
  EXPECT_EQ(s.slave.controller.k[1], paper.slave.controller.k[1]);
  EXPECT_EQ(s.master.initial_q[1], 1.5);
  EXPECT_EQ(s.master.initial_q[0], paper.master.initial_q[0]);
  EXPECT_EQ(std::get<CirclePath>(s.trajectory).center[0], 0.45);
  EXPECT_EQ(std::get<CirclePath>(s.trajectory).center[1], std::get<CirclePath>(paper.trajectory).center[1]);
  EXPECT_EQ(s.simulation.duration, 2.5);
  EXPECT_EQ(s.simulation.integrator, IntegratorKind::rosenbrock23);
  EXPECT_EQ(s.slave.controller.lambda, Vector2(4.0, 6.0));
  // Untouched: the master's leg and the slave's other parameters.
  EXPECT_EQ(s.master.leg.physical()->me, paper.master.leg.physical()->me);
  EXPECT_EQ(s.slave.leg.physical()->Ie, paper.slave.leg.physical()->Ie);
  EXPECT_EQ(s.slave.controller.boundary_layer, paper.slave.controller.boundary_layer);
}

TEST(SweepCaseScenario, AnIntegerKeyStaysAnIntegerAndTheReaderJudgesTheRest) {
  const SweepSpec spec =
      parse(paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"trajectory.knee\"\nvalues = [-1, 0.5]\n"));
  const std::vector<SweepCase> cases = expand_cases(spec);
  ASSERT_EQ(cases.size(), 2u);
  EXPECT_EQ(std::get<CirclePath>(case_scenario(spec, cases[0]).trajectory).knee, -1);
  try {
    (void)case_scenario(spec, cases[1]);
    ADD_FAILURE() << "knee = 0.5 was accepted";
  } catch (const ScenarioError& error) {
    EXPECT_EQ(error.key(), "trajectory.knee");
  }
}

TEST(SweepCaseScenario, AValueTheReaderRefusesIsAScenarioErrorNamingTheKey) {
  const SweepSpec spec =
      parse(paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.leg.me\"\nvalues = [-1.0]\n"));
  try {
    (void)case_scenario(spec, expand_cases(spec)[0]);
    ADD_FAILURE() << "me = -1 was accepted";
  } catch (const ScenarioError& error) {
    EXPECT_EQ(error.key(), "slave.leg.me");
  }
}

// ---------------------------------------------------------------------------------------
// Refusals: each names its spec key.

constexpr const char* kOneParameter = "[[parameters]]\nkey = \"slave.leg.me\"\nvalues = [7.0]\n";

TEST(SweepSpecRefusal, AKeyTheBaseScenarioDoesNotHaveIsNamedAndNotCreated) {
  EXPECT_REFUSED(paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.leg.mee\"\nvalues = [7.0]\n"),
                 "parameters[0].key", "no key `mee` in [slave.leg]");
  EXPECT_REFUSED(paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.leg.mee\"\nvalues = [7.0]\n"),
                 "parameters[0].key", "does not create them");
  EXPECT_REFUSED(
      paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.sensor.noise\"\nvalues = [0.1]\n"),
      "parameters[0].key", "no key `sensor` in [slave]");
  EXPECT_REFUSED(paper_spec("type = \"grid\"", kOneParameter, "[fixed]\nsimulation.step = 0.001\n"),
                 "fixed.simulation.step", "no key `step` in [simulation]");
  EXPECT_REFUSED(
      paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.controller.k[2]\"\nvalues = [7.0]\n"),
      "parameters[0].key", "index 2 is out of range");
  EXPECT_REFUSED(paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.leg.me[0]\"\nvalues = [7.0]\n"),
                 "parameters[0].key", "not an array");
  EXPECT_REFUSED(
      paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.controller.switching\"\nvalues = [1]\n"),
      "parameters[0].key", "is a string in the base scenario; a swept parameter is a number");
  EXPECT_REFUSED(paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave..me\"\nvalues = [7.0]\n"),
                 "parameters[0].key", "an empty part");
}

TEST(SweepSpecRefusal, TheSpecsOwnKeys) {
  EXPECT_REFUSED("base = \"paper\"\nbogus = 1\n[design]\ntype = \"grid\"\n" + std::string(kOneParameter),
                 "bogus", "unknown key");
  EXPECT_REFUSED("[design]\ntype = \"grid\"\n" + std::string(kOneParameter), "base", "missing required key");
  EXPECT_REFUSED("base = \"paper\"\n" + std::string(kOneParameter), "design", "missing required table");
  EXPECT_REFUSED(paper_spec("type = \"random\"", kOneParameter), "design.type",
                 "\"grid\" | \"latin-hypercube\"");
  EXPECT_REFUSED(paper_spec("type = \"grid\"\nsamples = 3", kOneParameter), "design.samples", "unknown key");
  EXPECT_REFUSED(paper_spec("type = \"latin-hypercube\"\nseed = 1",
                            "[[parameters]]\nkey = \"slave.leg.me\"\n"
                            "relative = 0.1\n"),
                 "design.samples", "missing required key");
  EXPECT_REFUSED(paper_spec("type = \"latin-hypercube\"\nsamples = 0\nseed = 1",
                            "[[parameters]]\nkey = \"slave.leg.me\"\nrelative = 0.1\n"),
                 "design.samples", "got 0");
  EXPECT_REFUSED(paper_spec("type = \"latin-hypercube\"\nsamples = 4",
                            "[[parameters]]\nkey = \"slave.leg.me\"\nrelative = 0.1\n"),
                 "design.seed", "missing required key");
  EXPECT_REFUSED(paper_spec("type = \"grid\"", ""), "parameters", "missing required key");
  EXPECT_REFUSED(
      paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.leg.me\"\nstart = 1.0\nstop = 2.0\n"),
      "parameters[0].count", "missing required key");
  EXPECT_REFUSED(paper_spec("type = \"grid\"",
                            "[[parameters]]\nkey = \"slave.leg.me\"\nstart = 1.0\nstop = 2.0\ncount = 1\n"),
                 "parameters[0].count", "got 1, expected a whole number from 2");
  EXPECT_REFUSED(paper_spec("type = \"grid\"",
                            "[[parameters]]\nkey = \"slave.leg.me\"\nstart = 1.0\nstop = 2.0\ncount = 2.5\n"),
                 "parameters[0].count", "got a number");
  EXPECT_REFUSED(
      paper_spec("type = \"grid\"",
                 "[[parameters]]\nkey = \"slave.leg.me\"\nvalues = [1.0]\nrelative = 0.1\ncount = 2\n"),
      "parameters[0]", "exactly one of");
  EXPECT_REFUSED(paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.leg.me\"\nvalues = []\n"),
                 "parameters[0].values", "empty array");
  EXPECT_REFUSED(
      paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.leg.me\"\nvalues = [1.0, nan]\n"),
      "parameters[0].values[1]", "finite");
  EXPECT_REFUSED(
      paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.leg.me\"\nvalues = [1.0, \"2\"]\n"),
      "parameters[0].values[1]", "expected a number, got a string");
  EXPECT_REFUSED(
      paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.leg.me\"\nmin = 1.0\nmax = 2.0\n"),
      "parameters[0].min", "latin-hypercube key");
  EXPECT_REFUSED(paper_spec("type = \"grid\"",
                            "[[parameters]]\nkey = \"slave.leg.me\"\nstart = 0.0\nstop = 2.0\n"
                            "count = 3\nspacing = \"log\"\n"),
                 "parameters[0].spacing", "start > 0");
  EXPECT_REFUSED(
      paper_spec("type = \"grid\"", "[[parameters]]\nkey = \"slave.leg.me\"\nrelative = -0.1\ncount = 3\n"),
      "parameters[0].relative", "expected > 0");
  EXPECT_REFUSED(paper_spec("type = \"grid\"",
                            "[[parameters]]\nkey = \"slave.leg.delta_e\"\nrelative = 0.1\n"
                            "count = 3\n"),
                 "parameters[0].relative", "base value of slave.leg.delta_e is 0");
  EXPECT_REFUSED(paper_spec("type = \"latin-hypercube\"\nsamples = 4\nseed = 1",
                            "[[parameters]]\nkey = \"slave.leg.me\"\nmin = 2.0\nmax = 1.0\n"),
                 "parameters[0].max", "expected > min");
  EXPECT_REFUSED(paper_spec("type = \"latin-hypercube\"\nsamples = 4\nseed = 1",
                            "[[parameters]]\nkey = \"slave.leg.me\"\nvalues = [1.0]\n"),
                 "parameters[0].values", "is a grid key");
  EXPECT_REFUSED(paper_spec("type = \"grid\"", std::string(kOneParameter) + kOneParameter),
                 "parameters[1].key", "swept twice");
  EXPECT_REFUSED(paper_spec("type = \"grid\"", kOneParameter, "[fixed]\n\"slave.leg.me\" = 7.0\n"),
                 "parameters[0].key", "also in [fixed]");
  EXPECT_REFUSED(paper_spec("type = \"grid\"", kOneParameter, "[figures]\nsync_time = \"joint3\"\n"),
                 "figures.sync_time", "\"max\" | \"joint1\" | \"joint2\"");
  EXPECT_REFUSED(paper_spec("type = \"grid\"", kOneParameter, "[fixed]\nsimulation.duration = -1.0\n"),
                 "fixed", "simulation.duration");
  EXPECT_REFUSED("base = \"no-such-scenario.toml\"\n[design]\ntype = \"grid\"\n" + std::string(kOneParameter),
                 "base", "cannot read the base scenario test/no-such-scenario.toml");
  EXPECT_REFUSED("base = \"paper\"\n[design\n", "", "not valid TOML");
  // A spec goes through the same guard as a scenario (src/io/toml_text.cpp): toml++ 3.3 must
  // not see a non-ASCII character where whitespace may come.
  EXPECT_REFUSED("base = \"paper\"\xc2\xa7\n", "",
                 ":1:15: not valid TOML: a character that is not ASCII (U+00A7)");
}

TEST(SweepSpecRefusal, AGridOfMoreThanTheMostCasesIsRefusedBeforeExpanding) {
  const SweepSpec spec =
      parse(paper_spec("type = \"grid\"",
                       "[[parameters]]\nkey = \"slave.leg.me\"\nrelative = 0.1\ncount = 1000\n"
                       "[[parameters]]\nkey = \"slave.leg.Ie\"\nrelative = 0.1\ncount = 1000\n"
                       "[[parameters]]\nkey = \"slave.leg.m1\"\nrelative = 0.1\ncount = 1000\n"));
  try {
    (void)expand_cases(spec);
    ADD_FAILURE() << "a grid of 10^9 cases was expanded";
  } catch (const SweepSpecError& error) {
    EXPECT_EQ(error.key(), "design");
  }
}

TEST(SweepSpec, BasePathIsRelativeToTheSpecAndTheHashFollowsBothTexts) {
  const fs::path dir = fs::temp_directory_path() / ("legsync-sweep-spec-" + std::to_string(::getpid()));
  fs::create_directories(dir / "scenarios");
  { std::ofstream(dir / "scenarios" / "mine.toml") << paper_scenario_text(); }
  const std::string text =
      "base = \"scenarios/mine.toml\"\n[design]\ntype = \"grid\"\n" + std::string(kOneParameter);
  { std::ofstream(dir / "spec.toml") << text; }
  const SweepSpec a = read_sweep_spec(dir / "spec.toml");
  EXPECT_EQ(a.base_path, dir / "scenarios" / "mine.toml");
  EXPECT_EQ(a.name, "spec");
  EXPECT_EQ(a.hash.size(), 16u);
  EXPECT_EQ(read_sweep_spec(dir / "spec.toml").hash, a.hash);
  // The same spec text on another base text is another sweep.
  { std::ofstream(dir / "scenarios" / "mine.toml") << paper_scenario_text() << "\n# edited\n"; }
  EXPECT_NE(read_sweep_spec(dir / "spec.toml").hash, a.hash);
  // And another spec text (a comment) on the same base.
  EXPECT_NE(parse_sweep_spec(text + "# edited\n", dir / "spec.toml").hash,
            read_sweep_spec(dir / "spec.toml").hash);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace legsync
