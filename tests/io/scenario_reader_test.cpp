// The scenario contract (SCENARIO.md): every refusal names its key and what was expected.
//
// Each refusal case starts from the paper scenario (SCENARIO.md's example), applies one
// mutation to its TOML text and checks that parse_scenario refuses it with a ScenarioError
// whose key() is the key at fault and whose what() ("key: message") says what was expected.
// Starting from a valid file means each case fails for exactly one reason.
#include "legsync/io/scenario_reader.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "legsync/scenario/scenario.hpp"

namespace legsync {
namespace {

// ---------------------------------------------------------------------------------------
// A small editor of TOML text, line by line and table-aware (the same key, e.g. `lambda`,
// appears in several tables). Every edit throws std::logic_error when its target is not
// found, so a typo in a test case cannot turn into a mutation that silently does nothing.
// ---------------------------------------------------------------------------------------
class TomlText {
 public:
  explicit TomlText(std::string_view text) {
    std::istringstream in{std::string(text)};
    for (std::string line; std::getline(in, line);) lines_.push_back(line);
  }

  /// Replaces the value of `key` in `table` ("" = the top level).
  TomlText& set(std::string_view table, std::string_view key, std::string_view value) {
    lines_[find_key(table, key)] = std::string(key) + " = " + std::string(value);
    return *this;
  }
  /// Renames `key` in `table`, keeping its value (a misspelled key).
  TomlText& rename(std::string_view table, std::string_view key, std::string_view new_key) {
    std::string& line = lines_[find_key(table, key)];
    line = std::string(new_key) + line.substr(line.find('=') - 1);
    return *this;
  }
  /// Deletes the line of `key` in `table`.
  TomlText& remove(std::string_view table, std::string_view key) {
    lines_.erase(lines_.begin() + static_cast<std::ptrdiff_t>(find_key(table, key)));
    return *this;
  }
  /// Adds `line` to `table` (first in the table; at the end of the top level for "").
  TomlText& add(std::string_view table, std::string_view line) {
    const auto [begin, end] = body(table);
    const std::size_t at = table.empty() ? end : begin;
    lines_.insert(lines_.begin() + static_cast<std::ptrdiff_t>(at), std::string(line));
    return *this;
  }
  /// Deletes the table's header and its body.
  TomlText& remove_table(std::string_view table) {
    const auto [begin, end] = body(table);
    lines_.erase(lines_.begin() + static_cast<std::ptrdiff_t>(begin) - 1,
                 lines_.begin() + static_cast<std::ptrdiff_t>(end));
    return *this;
  }
  /// Appends text (e.g. a whole table) at the end of the file.
  TomlText& append(std::string_view text) {
    std::istringstream in{std::string(text)};
    for (std::string line; std::getline(in, line);) lines_.push_back(line);
    return *this;
  }
  /// The 1-based line number of `key` in `table`.
  [[nodiscard]] int line_of(std::string_view table, std::string_view key) const {
    return static_cast<int>(find_key(table, key)) + 1;
  }
  [[nodiscard]] std::string str() const {
    std::string text;
    for (const std::string& line : lines_) text += line + "\n";
    return text;
  }

 private:
  static std::string trim(std::string_view s) {
    const auto first = s.find_first_not_of(" \t");
    if (first == std::string_view::npos) return "";
    const auto last = s.find_last_not_of(" \t");
    return std::string(s.substr(first, last - first + 1));
  }
  static bool is_header(const std::string& line) { return trim(line).starts_with("["); }

  /// [begin, end) of the lines of `table`'s body.
  [[nodiscard]] std::pair<std::size_t, std::size_t> body(std::string_view table) const {
    std::size_t begin = 0;
    if (!table.empty()) {
      const std::string header = "[" + std::string(table) + "]";
      while (begin < lines_.size() && trim(lines_[begin]) != header) ++begin;
      if (begin == lines_.size()) throw std::logic_error("no table " + header);
      ++begin;
    }
    std::size_t end = begin;
    while (end < lines_.size() && !is_header(lines_[end])) ++end;
    return {begin, end};
  }

  [[nodiscard]] std::size_t find_key(std::string_view table, std::string_view key) const {
    const auto [begin, end] = body(table);
    for (std::size_t i = begin; i < end; ++i) {
      const std::string line = trim(lines_[i]);
      if (line.starts_with("#")) continue;
      const auto equals = line.find('=');
      if (equals != std::string::npos && trim(line.substr(0, equals)) == key) return i;
    }
    throw std::logic_error("no key " + std::string(key) + " in table [" + std::string(table) + "]");
  }

  std::vector<std::string> lines_;
};

TomlText paper_text() { return TomlText(paper_scenario_text()); }

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

/// The error parse_scenario throws for `text`, or nullopt (with a test failure) if it
/// accepts it.
std::optional<ScenarioError> refusal_of(const std::string& text) {
  try {
    (void)parse_scenario(text, "mutated.toml");
  } catch (const ScenarioError& error) {
    return error;
  }
  ADD_FAILURE() << "the scenario was accepted:\n" << text;
  return std::nullopt;
}

/// The master leg of the paper in base form, computed from its physical form (so both
/// forms describe the same leg), as the body of a [master.leg] table.
std::string base_form_table(const std::string& leg, const BaseLegParameters& b) {
  std::ostringstream out;
  out.precision(17);
  out << "[" << leg << ".leg]\n"
      << "alpha = " << b.alpha << "\nbeta = " << b.beta << "\nepsilon = " << b.epsilon << "\neta = " << b.eta
      << "\nrho1 = " << b.rho1 << "\nrho2 = " << b.rho2 << "\nl1 = " << b.l1 << "\nl2 = " << b.l2 << "\n";
  return out.str();
}

/// Replaces `leg`'s physical-form [*.leg] table by the same leg in base form.
void use_base_form(TomlText& text, const std::string& leg) {
  const Scenario paper = paper_scenario();
  const LegModel& model = leg == "master" ? paper.master.leg : paper.slave.leg;
  text.remove_table(leg + ".leg").append(base_form_table(leg, model.base()));
}

/// Turns `leg`'s controller into the regressor gain with bounds pbar = |p| + 0.5, xi = 0.1.
void use_regressor_gain(TomlText& text, const std::string& leg) {
  const std::string table = leg + ".controller";
  text.set(table, "gain", "\"regressor\"").remove(table, "k");
  text.add(table,
           leg == "master" ? "pbar = [7.2333, 3.9, 3.5, 0.5]" : "pbar = [14.5471, 7.2108, 6.7775, 0.5]");
  text.add(table, "xi = 0.1");
}

// ---------------------------------------------------------------------------------------
// The table of refusals.
// ---------------------------------------------------------------------------------------
using Edit = std::function<void(TomlText&)>;

struct Refusal {
  std::string name;      ///< the test's name
  Edit edit;             ///< the one mutation of the paper scenario
  std::string key;       ///< the expected ScenarioError::key()
  std::string expected;  ///< a word of what was expected, in what()
};

void PrintTo(const Refusal& refusal, std::ostream* out) { *out << refusal.name; }

Edit set(std::string table, std::string key, std::string value) {
  return [=](TomlText& t) { t.set(table, key, value); };
}
Edit remove(std::string table, std::string key) {
  return [=](TomlText& t) { t.remove(table, key); };
}
Edit add(std::string table, std::string line) {
  return [=](TomlText& t) { t.add(table, line); };
}
Edit remove_table(std::string table) {
  return [=](TomlText& t) { t.remove_table(table); };
}
Edit append(std::string text) {
  return [=](TomlText& t) { t.append(text); };
}
/// Several edits that together make one mutation (e.g. switch to rk4, then break step).
Edit then(std::vector<Edit> edits) {
  return [=](TomlText& t) {
    for (const Edit& e : edits) e(t);
  };
}
Edit base_form(std::string leg) {
  return [=](TomlText& t) { use_base_form(t, leg); };
}
Edit regressor_gain(std::string leg) {
  return [=](TomlText& t) { use_regressor_gain(t, leg); };
}
Edit rk4() { return set("simulation", "integrator", "\"rk4\""); }

/// "master.leg" -> "MasterLeg", for test names.
std::string camel(const std::string& dotted) {
  std::string name;
  bool upper = true;
  for (char c : dotted) {
    if (c == '.' || c == '_' || c == '[' || c == ']') {
      upper = true;
    } else {
      name += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
      upper = false;
    }
  }
  return name;
}

const char* const kLegs[] = {"master", "slave"};
const char* const kPhysicalKeys[] = {"m1", "l1", "lc1", "I1", "me", "lce", "Ie", "delta_e", "l2"};
const char* const kBaseKeys[] = {"alpha", "beta", "epsilon", "eta", "rho1", "rho2", "l1", "l2"};

std::vector<Refusal> unknown_keys() {
  const std::string word = "unknown key";
  std::vector<Refusal> cases = {
      {"TopLevel", add("", "colour = \"red\""), "colour", word},
      {"TopLevelTable", append("[plot]\nwidth = 800"), "plot", word},
      {"Simulation", add("simulation", "method = \"rk45\""), "simulation.method", word},
      {"SimulationMisspelled", [](TomlText& t) { t.rename("simulation", "duration", "duraton"); },
       "simulation.duraton", word},
      {"Trajectory", add("trajectory", "height = 1.0"), "trajectory.height", word},
      {"Sync", add("sync", "delay = 5.0"), "sync.delay", word},
      {"Metrics", add("metrics", "tolerance = 0.01"), "metrics.tolerance", word},
  };
  for (const std::string leg : kLegs) {
    cases.push_back(
        {camel(leg) + "Table", append("[" + leg + ".sensor]\nnoise = 0.1"), leg + ".sensor", word});
    cases.push_back({camel(leg) + "Leg", add(leg + ".leg", "m2 = 1.0"), leg + ".leg.m2", word});
    cases.push_back(
        {camel(leg) + "Controller", add(leg + ".controller", "kd = 1.0"), leg + ".controller.kd", word});
    cases.push_back(
        {camel(leg) + "Initial", add(leg + ".initial", "ddq = [0.0, 0.0]"), leg + ".initial.ddq", word});
  }
  return cases;
}

std::vector<Refusal> missing_keys() {
  const std::string word = "required";
  std::vector<Refusal> cases;
  for (const std::string key : {"duration", "integrator", "output_dt", "rtol", "atol"}) {
    cases.push_back({"Simulation" + camel(key), remove("simulation", key), "simulation." + key, word});
  }
  cases.push_back({"SimulationStepForRk4", rk4(), "simulation.step", word});
  for (const std::string key : {"type", "center", "radius", "omega", "phase", "knee"}) {
    cases.push_back({"Trajectory" + camel(key), remove("trajectory", key), "trajectory." + key, word});
  }
  cases.push_back({"SyncMode", remove("sync", "mode"), "sync.mode", word});
  for (const std::string leg : kLegs) {
    const std::string L = camel(leg);
    for (const std::string key : kPhysicalKeys) {
      cases.push_back({L + "LegPhysical" + camel(key), remove(leg + ".leg", key), leg + ".leg." + key, word});
    }
    for (const std::string key : kBaseKeys) {
      cases.push_back({L + "LegBase" + camel(key), then({base_form(leg), remove(leg + ".leg", key)}),
                       leg + ".leg." + key, word});
    }
    const std::string c = leg + ".controller";
    for (const std::string key : {"type", "lambda", "switching", "gain", "boundary_layer", "k"}) {
      cases.push_back({L + "Controller" + camel(key), remove(c, key), c + "." + key, word});
    }
    cases.push_back({L + "ControllerBoundaryLayerForTanh",
                     then({set(c, "switching", "\"tanh\""), remove(c, "boundary_layer")}),
                     c + ".boundary_layer", word});
    cases.push_back({L + "ControllerPbarForRegressor", then({regressor_gain(leg), remove(c, "pbar")}),
                     c + ".pbar", word});
    cases.push_back(
        {L + "ControllerXiForRegressor", then({regressor_gain(leg), remove(c, "xi")}), c + ".xi", word});
    // Giving one bound with a constant gain asks for the other too (check designs gains from both).
    cases.push_back({L + "ControllerXiWithPbar", add(c, "pbar = [20.0, 10.0, 10.0, 1.0]"), c + ".xi", word});
    for (const std::string key : {"q", "dq"}) {
      cases.push_back(
          {L + "Initial" + camel(key), remove(leg + ".initial", key), leg + ".initial." + key, word});
    }
    // Whole tables.
    for (const std::string table : {"leg", "controller", "initial"}) {
      cases.push_back(
          {L + camel(table) + "Table", remove_table(leg + "." + table), leg + "." + table, "missing"});
    }
    cases.push_back({L + "AllTables",
                     then({remove_table(leg + ".leg"), remove_table(leg + ".controller"),
                           remove_table(leg + ".initial")}),
                     leg, "missing"});
  }
  for (const std::string table : {"simulation", "trajectory", "sync"}) {
    cases.push_back({camel(table) + "Table", remove_table(table), table, "missing"});
  }
  return cases;
}

std::vector<Refusal> wrong_types() {
  return {
      {"StringForNumber", set("simulation", "duration", "\"15\""), "simulation.duration", "got a string"},
      {"TableForNumber", set("simulation", "duration", "{ value = 15.0 }"), "simulation.duration",
       "got a table"},
      {"DateForNumber", set("simulation", "output_dt", "1979-05-27"), "simulation.output_dt", "got a date"},
      {"ArrayForNumber", set("trajectory", "radius", "[0.4]"), "trajectory.radius", "got an array"},
      {"BooleanForNumber", set("trajectory", "knee", "true"), "trajectory.knee", "got a boolean"},
      {"StringForKnee", set("trajectory", "knee", "\"1\""), "trajectory.knee", "got a string"},
      {"NumberForIntegrator", set("simulation", "integrator", "4"), "simulation.integrator",
       "got an integer"},
      {"NumberForName", set("", "name", "42"), "name", "expected a string"},
      {"NumberForMode", set("sync", "mode", "1.0"), "sync.mode", "got a number"},
      {"BooleanForSwitching", set("master.controller", "switching", "true"), "master.controller.switching",
       "got a boolean"},
      {"ArrayForString", set("trajectory", "type", "[\"circle\"]"), "trajectory.type", "got an array"},
      {"NumberForArray", set("trajectory", "center", "0.5"), "trajectory.center", "an array of 2 numbers"},
      {"ShortArray", set("trajectory", "center", "[0.5]"), "trajectory.center", "an array of 2 numbers"},
      {"LongArray", set("trajectory", "center", "[0.5, -1.0, 0.0]"), "trajectory.center",
       "an array of 2 numbers"},
      {"EmptyArray", set("master.initial", "q", "[]"), "master.initial.q", "an array of 2 numbers"},
      {"LongLambda", set("master.controller", "lambda", "[5.0, 5.0, 5.0]"), "master.controller.lambda",
       "2 numbers"},
      {"ShortK", set("slave.controller", "k", "[1218.36]"), "slave.controller.k", "2 numbers"},
      {"ShortPbar", then({regressor_gain("slave"), set("slave.controller", "pbar", "[14.5, 7.2, 6.8]")}),
       "slave.controller.pbar", "4 numbers"},
      {"StringInArray", set("master.controller", "lambda", "[5.0, \"5\"]"), "master.controller.lambda[1]",
       "got a string"},
      {"ArrayInArray", set("slave.initial", "dq", "[0.0, [0.0]]"), "slave.initial.dq[1]", "got an array"},
      {"StringForMass", set("master.leg", "m1", "\"1.0\""), "master.leg.m1", "got a string"},
      {"StringForTolerance", set("metrics", "sync_tolerance", "\"1%\""), "metrics.sync_tolerance",
       "got a string"},
      {"NumberForTable", then({remove_table("simulation"), add("", "simulation = 15.0")}), "simulation",
       "expected a table"},
      {"NumberForOptionalTable", then({remove_table("metrics"), add("", "metrics = 0.01")}), "metrics",
       "expected a table"},
  };
}

std::vector<Refusal> non_finite_values() {
  const std::string word = "finite";
  std::vector<Refusal> cases;
  for (const std::string value : {"nan", "inf", "-inf", "+nan"}) {
    const std::string v = value == "-inf" ? "MinusInf" : (value == "+nan" ? "PlusNan" : camel(value));
    cases.push_back({"Duration" + v, set("simulation", "duration", value), "simulation.duration", word});
  }
  const std::vector<Refusal> more = {
      {"Rtol", set("simulation", "rtol", "nan"), "simulation.rtol", word},
      {"Atol", set("simulation", "atol", "inf"), "simulation.atol", word},
      {"MaxStep", set("simulation", "max_step", "inf"), "simulation.max_step", word},
      {"OutputDt", set("simulation", "output_dt", "nan"), "simulation.output_dt", word},
      {"Step", then({rk4(), add("simulation", "step = inf")}), "simulation.step", word},
      {"Center", set("trajectory", "center", "[nan, -1.0]"), "trajectory.center[0]", word},
      {"Radius", set("trajectory", "radius", "inf"), "trajectory.radius", word},
      {"Omega", set("trajectory", "omega", "nan"), "trajectory.omega", word},
      {"Phase", set("trajectory", "phase", "-inf"), "trajectory.phase", word},
      {"Knee", set("trajectory", "knee", "nan"), "trajectory.knee", word},
      {"Period", add("sync", "period = inf"), "sync.period", word},
      {"MasterMass", set("master.leg", "m1", "nan"), "master.leg.m1", word},
      {"SlaveLength", set("slave.leg", "lce", "inf"), "slave.leg.lce", word},
      {"SlaveDeltaE", set("slave.leg", "delta_e", "nan"), "slave.leg.delta_e", word},
      {"BaseAlpha", then({base_form("master"), set("master.leg", "alpha", "inf")}), "master.leg.alpha", word},
      {"Lambda", set("master.controller", "lambda", "[inf, 5.0]"), "master.controller.lambda[0]", word},
      {"BoundaryLayer", set("slave.controller", "boundary_layer", "nan"), "slave.controller.boundary_layer",
       word},
      {"K", set("slave.controller", "k", "[1218.36, nan]"), "slave.controller.k[1]", word},
      {"Pbar", then({regressor_gain("master"), set("master.controller", "pbar", "[7.0, 3.9, inf, 0.5]")}),
       "master.controller.pbar[2]", word},
      {"Xi", then({regressor_gain("master"), set("master.controller", "xi", "inf")}), "master.controller.xi",
       word},
      {"InitialQ", set("master.initial", "q", "[nan, 1.5]"), "master.initial.q[0]", word},
      {"InitialDq", set("slave.initial", "dq", "[0.0, -inf]"), "slave.initial.dq[1]", word},
      {"SyncTolerance", set("metrics", "sync_tolerance", "nan"), "metrics.sync_tolerance", word},
  };
  cases.insert(cases.end(), more.begin(), more.end());
  return cases;
}

std::vector<Refusal> out_of_range() {
  const std::string positive = "> 0";
  const std::string non_negative = ">= 0";
  return {
      {"DurationZero", set("simulation", "duration", "0.0"), "simulation.duration", positive},
      {"DurationNegative", set("simulation", "duration", "-15.0"), "simulation.duration", positive},
      {"RtolZero", set("simulation", "rtol", "0.0"), "simulation.rtol", ">="},
      {"RtolNegative", set("simulation", "rtol", "-1e-3"), "simulation.rtol", ">="},
      {"AtolZero", set("simulation", "atol", "0.0"), "simulation.atol", positive},
      {"AtolNegative", set("simulation", "atol", "-1e-6"), "simulation.atol", positive},
      {"OutputDtZero", set("simulation", "output_dt", "0.0"), "simulation.output_dt", positive},
      {"OutputDtNegative", set("simulation", "output_dt", "-0.001"), "simulation.output_dt", positive},
      // The implementation's own guard: a typo in output_dt must not fill the disk.
      {"OutputDtTooManyRows", set("simulation", "output_dt", "1e-9"), "simulation.output_dt", "rows"},
      {"MaxStepZero", set("simulation", "max_step", "0.0"), "simulation.max_step", positive},
      {"MaxStepNegative", set("simulation", "max_step", "-0.01"), "simulation.max_step", positive},
      {"StepZero", then({rk4(), add("simulation", "step = 0.0")}), "simulation.step", positive},
      {"StepNegative", then({rk4(), add("simulation", "step = -0.001")}), "simulation.step", positive},
      {"RadiusZero", set("trajectory", "radius", "0.0"), "trajectory.radius", positive},
      {"RadiusNegative", set("trajectory", "radius", "-0.4"), "trajectory.radius", positive},
      {"KneeZero", set("trajectory", "knee", "0"), "trajectory.knee", "1 or -1"},
      {"KneeTwo", set("trajectory", "knee", "2"), "trajectory.knee", "1 or -1"},
      {"KneeMinusTwo", set("trajectory", "knee", "-2"), "trajectory.knee", "1 or -1"},
      {"KneeFraction", set("trajectory", "knee", "0.5"), "trajectory.knee", "1 or -1"},
      {"PeriodZero", then({set("sync", "mode", "\"anti-phase\""), add("sync", "period = 0.0")}),
       "sync.period", positive},
      {"PeriodNegative", then({set("sync", "mode", "\"anti-phase\""), add("sync", "period = -10.0")}),
       "sync.period", positive},
      {"SyncToleranceZero", set("metrics", "sync_tolerance", "0.0"), "metrics.sync_tolerance", positive},
      {"SyncToleranceNegative", set("metrics", "sync_tolerance", "-0.01"), "metrics.sync_tolerance",
       positive},
      {"LambdaFirstZero", set("master.controller", "lambda", "[0.0, 5.0]"), "master.controller.lambda[0]",
       positive},
      {"LambdaSecondNegative", set("slave.controller", "lambda", "[5.0, -5.0]"), "slave.controller.lambda[1]",
       positive},
      {"BoundaryLayerZero", set("master.controller", "boundary_layer", "0.0"),
       "master.controller.boundary_layer", positive},
      {"BoundaryLayerNegativeTanh",
       then({set("slave.controller", "switching", "\"tanh\""),
             set("slave.controller", "boundary_layer", "-0.05")}),
       "slave.controller.boundary_layer", positive},
      {"KFirstZero", set("slave.controller", "k", "[0.0, 150.44]"), "slave.controller.k[0]", positive},
      {"KSecondNegative", set("master.controller", "k", "[127.25, -42.67]"), "master.controller.k[1]",
       positive},
      {"PbarNegative",
       then({regressor_gain("master"), set("master.controller", "pbar", "[-1.0, 3.9, 3.5, 0.5]")}),
       "master.controller.pbar[0]", non_negative},
      {"PbarLastNegative",
       then({regressor_gain("slave"), set("slave.controller", "pbar", "[14.5, 7.2, 6.8, -0.5]")}),
       "slave.controller.pbar[3]", non_negative},
      {"XiNegative", then({regressor_gain("slave"), set("slave.controller", "xi", "-0.1")}),
       "slave.controller.xi", non_negative},
      {"MassM1Negative", set("master.leg", "m1", "-1.0"), "master.leg.m1", "mass"},
      {"MassMeNegative", set("master.leg", "me", "-3.0"), "master.leg.me", "mass"},
      {"SlaveMassNegative", set("slave.leg", "m1", "-2.2"), "slave.leg.m1", "mass"},
      {"LengthL1Zero", set("master.leg", "l1", "0.0"), "master.leg.l1", "length"},
      {"LengthL1Negative", set("slave.leg", "l1", "-0.9"), "slave.leg.l1", "length"},
      {"LengthL2Zero", set("master.leg", "l2", "0.0"), "master.leg.l2", "length"},
      {"LengthLc1Zero", set("master.leg", "lc1", "0.0"), "master.leg.lc1", "length"},
      {"LengthLceNegative", set("slave.leg", "lce", "-0.9"), "slave.leg.lce", "length"},
      {"InertiaI1Negative", set("master.leg", "I1", "-0.1"), "master.leg.I1", "inertia"},
      {"InertiaIeNegative", set("slave.leg", "Ie", "-0.4"), "slave.leg.Ie", "inertia"},
      // A massless thigh and a point-mass shank: every mass >= 0, but H(q) is singular
      // (alpha beta - beta^2 - epsilon^2 = 0), so the dynamics cannot be integrated.
      {"PhysicalHSingular",
       then({set("master.leg", "m1", "0.0"), set("master.leg", "I1", "0.0"), set("master.leg", "Ie", "0.0")}),
       "master.leg", "positive definite"},
      // Massless shank without inertia (me = 0 and Ie = 0, each allowed alone): beta = 0, H
      // singular. The leg is given in physical form, so the key is the leg, not a base key
      // ("beta") the file does not have.
      {"PhysicalShankWithoutInertia", then({set("master.leg", "me", "0.0"), set("master.leg", "Ie", "0.0")}),
       "master.leg", "beta"},
      {"BaseLengthZero", then({base_form("master"), set("master.leg", "l2", "0.0")}), "master.leg.l2",
       "length"},
      {"BaseBetaZero", then({base_form("slave"), set("slave.leg", "beta", "0.0")}), "slave.leg.beta", "> 0"},
      // alpha = beta: alpha beta - beta^2 - epsilon^2 = -epsilon^2 < 0.
      {"BaseHNotPositiveDefinite", then({base_form("master"), set("master.leg", "alpha", "3.4")}),
       "master.leg", "positive definite"},
  };
}

std::vector<Refusal> enum_values() {
  return {
      {"IntegratorEuler", set("simulation", "integrator", "\"euler\""), "simulation.integrator", "\"rk4\""},
      // Values are case-sensitive, like TOML keys.
      {"IntegratorUpperCase", set("simulation", "integrator", "\"DOPRI5\""), "simulation.integrator",
       "\"dopri5\""},
      {"TrajectorySquare", set("trajectory", "type", "\"square\""), "trajectory.type", "\"circle\""},
      {"SyncSideways", set("sync", "mode", "\"sideways\""), "sync.mode", "\"anti-phase\""},
      {"ControllerPid", set("master.controller", "type", "\"pid\""), "master.controller.type", "\"smc\""},
      {"SwitchingFoo", set("master.controller", "switching", "\"foo\""), "master.controller.switching",
       "\"saturation\""},
      {"GainBar", set("slave.controller", "gain", "\"bar\""), "slave.controller.gain", "\"regressor\""},
  };
}

std::vector<Refusal> mixed_leg_forms() {
  return {
      {"MasterPhysicalPlusAlpha", add("master.leg", "alpha = 6.7333"), "master.leg", "both forms"},
      {"SlavePhysicalPlusEta", add("slave.leg", "eta = 0.0"), "slave.leg", "both forms"},
      {"MasterBasePlusMe", then({base_form("master"), add("master.leg", "me = 3.0")}), "master.leg",
       "both forms"},
  };
}

// SCENARIO.md gives each key a range regardless of the integrator or switching chosen: a
// key that is ignored for the chosen one (and draws a warning) is still refused out of range,
// since an out-of-range value is a mistake whichever way the file is read.
std::vector<Refusal> ignored_but_out_of_range() {
  const std::string positive = "> 0";
  return {
      {"StepNegativeWithDopri5", add("simulation", "step = -0.001"), "simulation.step", positive},
      {"RtolNegativeWithRk4",
       then({rk4(), add("simulation", "step = 0.001"), set("simulation", "rtol", "-1e-3")}),
       "simulation.rtol", ">"},
      {"MaxStepZeroWithRk4",
       then({rk4(), add("simulation", "step = 0.001"), set("simulation", "max_step", "0.0")}),
       "simulation.max_step", positive},
      {"BoundaryLayerNegativeWithSign",
       then({set("master.controller", "switching", "\"sign\""),
             set("master.controller", "boundary_layer", "-0.05")}),
       "master.controller.boundary_layer", positive},
  };
}

std::vector<Refusal> other_rules() {
  return {
      // Anti-phase needs a period: a circle with omega = 0 has none.
      {"AntiPhaseWithoutPeriod",
       then({set("sync", "mode", "\"anti-phase\""), set("trajectory", "omega", "0.0")}), "sync.period",
       "required"},
      // Found by fuzz/scenario_reader_fuzzer: omega = 1e300 was accepted, with an infinite
      // desired acceleration radius omega^2 (and a path check of 10^7 points).
      {"OmegaWithInfiniteAcceleration", set("trajectory", "omega", "1e300"), "trajectory.omega",
       "radius * omega^2"},
  };
}

class ScenarioRefusalTest : public ::testing::TestWithParam<Refusal> {};

TEST_P(ScenarioRefusalTest, NamesTheKeyAndWhatWasExpected) {
  const Refusal& c = GetParam();
  TomlText text = paper_text();
  c.edit(text);
  const std::optional<ScenarioError> error = refusal_of(text.str());
  if (!error) return;
  EXPECT_EQ(error->key(), c.key) << error->what();
  // what() is "key: message".
  EXPECT_TRUE(std::string(error->what()).starts_with(c.key + ": ")) << error->what();
  EXPECT_TRUE(Contains(error->what(), c.expected));
}

std::string refusal_name(const ::testing::TestParamInfo<Refusal>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(UnknownKey, ScenarioRefusalTest, ::testing::ValuesIn(unknown_keys()), refusal_name);
INSTANTIATE_TEST_SUITE_P(MissingKey, ScenarioRefusalTest, ::testing::ValuesIn(missing_keys()), refusal_name);
INSTANTIATE_TEST_SUITE_P(WrongType, ScenarioRefusalTest, ::testing::ValuesIn(wrong_types()), refusal_name);
INSTANTIATE_TEST_SUITE_P(NonFinite, ScenarioRefusalTest, ::testing::ValuesIn(non_finite_values()),
                         refusal_name);
INSTANTIATE_TEST_SUITE_P(OutOfRange, ScenarioRefusalTest, ::testing::ValuesIn(out_of_range()), refusal_name);
INSTANTIATE_TEST_SUITE_P(NotInList, ScenarioRefusalTest, ::testing::ValuesIn(enum_values()), refusal_name);
INSTANTIATE_TEST_SUITE_P(BothLegForms, ScenarioRefusalTest, ::testing::ValuesIn(mixed_leg_forms()),
                         refusal_name);
INSTANTIATE_TEST_SUITE_P(IgnoredButOutOfRange, ScenarioRefusalTest,
                         ::testing::ValuesIn(ignored_but_out_of_range()), refusal_name);
INSTANTIATE_TEST_SUITE_P(Rule, ScenarioRefusalTest, ::testing::ValuesIn(other_rules()), refusal_name);

// ---------------------------------------------------------------------------------------
// Paths the master cannot follow: key "trajectory", the message names the time and point.
// ---------------------------------------------------------------------------------------
struct PathFailure {
  double t;
  Vector2 point;
};

/// The time and point in a path refusal: "... t = T s, point (x, y) = (X, Y) m ...".
std::optional<PathFailure> parse_path_failure(const std::string& message) {
  static const std::regex pattern(
      R"(t = ([-+0-9.eE]+) s, point \(x, y\) = \(([-+0-9.eE]+), ([-+0-9.eE]+)\))");
  std::smatch match;
  if (!std::regex_search(message, match, pattern)) return std::nullopt;
  return PathFailure{std::stod(match[1]), {std::stod(match[2]), std::stod(match[3])}};
}

/// The foot path x_d(t) of SCENARIO.md.
Vector2 circle_point(const Vector2& center, double radius, double omega, double phase, double t) {
  return center - radius * Vector2(std::cos(omega * t + phase), std::sin(omega * t + phase));
}

/// Checks the refusal of `text` as a path error and returns its time and point.
std::optional<PathFailure> path_refusal(const TomlText& text, const std::string& reason) {
  const std::optional<ScenarioError> error = refusal_of(text.str());
  if (!error) return std::nullopt;
  EXPECT_EQ(error->key(), "trajectory") << error->what();
  EXPECT_TRUE(std::string(error->what()).starts_with("trajectory: ")) << error->what();
  EXPECT_TRUE(Contains(error->what(), reason));
  const std::optional<PathFailure> failure = parse_path_failure(error->what());
  EXPECT_TRUE(failure.has_value()) << "no time and point in: " << error->what();
  return failure;
}

constexpr double kPaperOmega = 0.6283185307179586;

TEST(ScenarioPathTest, RadiusTooLargeIsOutOfReachAtTheStart) {
  // Radius 2 about (0.5, -1): the path starts at (2.5, -1), 2.69 m from the hip > l1 + l2 = 2 m.
  TomlText text = paper_text();
  text.set("trajectory", "radius", "2.0");
  const auto failure = path_refusal(text, "reach");
  ASSERT_TRUE(failure);
  EXPECT_EQ(failure->t, 0.0);
  EXPECT_NEAR(failure->point.x(), 2.5, 1e-9);
  EXPECT_NEAR(failure->point.y(), -1.0, 1e-9);
}

TEST(ScenarioPathTest, FarCenterIsOutOfReach) {
  TomlText text = paper_text();
  text.set("trajectory", "center", "[5.0, -1.0]");
  const auto failure = path_refusal(text, "reach");
  ASSERT_TRUE(failure);
  EXPECT_EQ(failure->t, 0.0);
  EXPECT_NEAR(failure->point.x(), 5.4, 1e-9);
  EXPECT_NEAR(failure->point.y(), -1.0, 1e-9);
}

TEST(ScenarioPathTest, PathLeavingTheReachMidwayNamesTheFirstTimeOutside) {
  // Center (1, -1), radius 0.8, phase 0: it starts 1.02 m from the hip, inside the reach,
  // and is farthest (2.21 m) at omega t = 3 pi / 4, t = 3.75 s; it leaves the 2 m reach before.
  TomlText text = paper_text();
  text.set("trajectory", "center", "[1.0, -1.0]")
      .set("trajectory", "radius", "0.8")
      .set("trajectory", "phase", "0.0");
  const Vector2 center(1.0, -1.0);
  const auto failure = path_refusal(text, "reach");
  ASSERT_TRUE(failure);
  EXPECT_GT(failure->t, 0.5);
  EXPECT_LT(failure->t, 3.75);
  // The point named is the path at the time named (6 significant digits), outside the reach...
  const Vector2 expected = circle_point(center, 0.8, kPaperOmega, 0.0, failure->t);
  EXPECT_NEAR(failure->point.x(), expected.x(), 1e-4);
  EXPECT_NEAR(failure->point.y(), expected.y(), 1e-4);
  EXPECT_GT(expected.norm(), 2.0 - 1e-5);
  // ... and the first such: a little earlier the path is still reachable.
  EXPECT_LT(circle_point(center, 0.8, kPaperOmega, 0.0, failure->t - 0.005).norm(), 2.0);
}

TEST(ScenarioPathTest, PathThroughTheStraightKneeIsSingular) {
  // Center (0, -1.6), radius 0.4 touches (0, -2.0), exactly l1 + l2 below the hip (a
  // straight knee, det J = 0), at omega t + pi = 5 pi / 2, t = 7.5 s. Every other point is
  // reachable, so the refusal must be about that point.
  TomlText text = paper_text();
  text.set("trajectory", "center", "[0.0, -1.6]");
  const std::optional<ScenarioError> error = refusal_of(text.str());
  ASSERT_TRUE(error);
  EXPECT_EQ(error->key(), "trajectory");
  const std::string what = error->what();
  EXPECT_TRUE(what.find("singular") != std::string::npos || what.find("reach") != std::string::npos) << what;
  const auto failure = parse_path_failure(what);
  ASSERT_TRUE(failure) << what;
  EXPECT_NEAR(failure->t, 7.5, 0.01);
  EXPECT_NEAR(failure->point.x(), 0.0, 5e-3);
  EXPECT_NEAR(failure->point.y(), -2.0, 1e-3);
}

TEST(ScenarioPathTest, PathThroughTheHipIsASingularFoldedKnee) {
  // Center (0, -0.4), radius 0.4 passes through the hip (fully folded knee, D = -1) at
  // omega t + pi = 3 pi / 2, t = 2.5 s.
  TomlText text = paper_text();
  text.set("trajectory", "center", "[0.0, -0.4]");
  const auto failure = path_refusal(text, "singular");
  ASSERT_TRUE(failure);
  EXPECT_NEAR(failure->t, 2.5, 0.01);
  EXPECT_NEAR(failure->point.norm(), 0.0, 5e-3);
}

TEST(ScenarioPathTest, OnlyTheRunsDurationIsChecked) {
  // The same straight-knee circle is refused because t = 7.5 s is in the run; a 5 s run
  // never gets there, so it is accepted.
  TomlText text = paper_text();
  text.set("trajectory", "center", "[0.0, -1.6]").set("simulation", "duration", "5.0");
  EXPECT_NO_THROW((void)parse_scenario(text.str()));
}

// ---------------------------------------------------------------------------------------
// Syntax errors and files.
// ---------------------------------------------------------------------------------------
TEST(ScenarioSyntaxTest, NotValidTomlNamesTheSourceAndLine) {
  TomlText text = paper_text();
  text.set("simulation", "output_dt", "= 0.001");
  const int line = text.line_of("simulation", "output_dt");
  try {
    (void)parse_scenario(text.str(), "broken.toml");
    FAIL() << "accepted invalid TOML";
  } catch (const ScenarioError& error) {
    EXPECT_EQ(error.key(), "");  // no key: the file is not TOML
    EXPECT_TRUE(Contains(error.what(), "broken.toml:" + std::to_string(line) + ":"));
    EXPECT_TRUE(Contains(error.what(), "TOML"));
  }
}

TEST(ScenarioSyntaxTest, UnclosedArrayIsASyntaxError) {
  TomlText text = paper_text();
  text.set("master.initial", "q", "[-1.5707963267948966, 1.5707963267948966");
  const std::optional<ScenarioError> error = refusal_of(text.str());
  ASSERT_TRUE(error);
  EXPECT_EQ(error->key(), "");
  EXPECT_TRUE(Contains(error->what(), "mutated.toml:"));
}

TEST(ScenarioSyntaxTest, DuplicateKeyIsASyntaxError) {
  // TOML forbids defining a key twice; the reader must not silently take either value.
  TomlText text = paper_text();
  text.add("simulation", "duration = 1.0");
  const std::optional<ScenarioError> error = refusal_of(text.str());
  ASSERT_TRUE(error);
  EXPECT_EQ(error->key(), "");
  EXPECT_TRUE(Contains(error->what(), "duration"));
}

// Found by fuzz/scenario_reader_fuzzer: toml++ 3.3 (Debian 12's) reaches
// __builtin_unreachable in its whitespace test for every character in U+00A1..U+0499,
// U+2C5E..U+3057 (but U+3000) and U+FB26..U+FEFE wherever whitespace may follow (upstream
// issues 190 and 295; src/io/toml_text.cpp). TOML allows such characters only in strings and
// comments: elsewhere the reader refuses them itself, with the line and column, before
// toml++ sees them; so it does after a backslash in a multi-line string.
TEST(ScenarioSyntaxTest, NonAsciiOutsideStringsAndCommentsIsRefusedBeforeToml) {
  struct Case {
    const char* name;
    std::string text;
    std::string where;      // "line:column"
    std::string character;  // as the message names it
  };
  const std::string paper(paper_scenario_text());
  const std::string header = "[master.leg]";
  std::string in_header = paper;
  in_header.replace(in_header.find(header), header.size(), "[master.\xd1\x93leg]");
  const int header_line =
      static_cast<int>(std::count(paper.begin(), paper.begin() + paper.find(header), '\n')) + 1;
  const std::vector<Case> cases = {
      // The fuzzer's input, cut down: a Cyrillic letter in a table header.
      {"TableHeader", in_header, std::to_string(header_line) + ":9:", "U+0453"},
      // Issue 295's two bytes, a combining mark alone.
      {"CombiningMarkAlone", "\xcc\xaa", "1:1:", "U+032A"},
      // After a value, where toml++ looks for whitespace or a comment.
      {"AfterAValue", "name = \"x\"\xc2\xa7\n", "1:11:", "U+00A7"},
      // Not UTF-8 at all.
      {"InvalidUtf8", "a = 1\n\xff\n", "2:1:", "byte 0xFF"},
      // The fuzzer's input of the 2026-12-13 CI run: a backslash, then U+FEF7 (the third
      // range), in a multi-line basic string, where toml++ asks whether a line-ending
      // backslash starts.
      {"AfterAnEscapesBackslash", "\"\"\"\\\"\"\\\xef\xbb\xb7.a", "1:8:", "U+FEF7"},
      // A backslash and spaces, then U+3001 (the second range): toml++ trims the spaces first.
      {"AfterABackslashAndSpaces", "s = \"\"\"a\\  \xe3\x80\x81\"\"\"\n", "1:12:", "U+3001"},
      // A later fuzzer's input: toml++ reads a value that starts with a sign or a digit ahead
      // to its end, quotes included, so `+"` starts no string.
      {"InAValueThatStartsWithASign",
       "# [\nen =+\"pap\xef\xbb\xbd"
       "0.2\n",
       "2:10:", "U+FEFD"},
      {"InAValueThatStartsWithADigit", "x = [1[\"\xe3\x80\x81\"]]\n", "1:9:", "U+3001"},
      // A quote glued to a value's end (`true"`) starts no string either.
      {"AfterAQuoteGluedToAValue", "x = true\"\xc2\xa7\"\n", "1:10:", "U+00A7"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    try {
      (void)parse_scenario(c.text, "u.toml");
      ADD_FAILURE() << "accepted";
    } catch (const ScenarioError& error) {
      EXPECT_EQ(error.key(), "");
      EXPECT_TRUE(Contains(
          error.what(),
          "u.toml:" + c.where + " not valid TOML: a character that is not ASCII (" + c.character + ")"))
          << error.what();
    }
  }
}

TEST(ScenarioSyntaxTest, NonAsciiInStringsAndCommentsIsStillRead) {
  // The same characters where TOML allows them: in comments, in basic, literal and
  // multi-line strings (also after a line-ending backslash, right after or once text has started).
  TomlText text = paper_text();
  text.set("", "name",
           "\"Ram\xc3\xadrez \xc2\xa7 \xd1\x93 \xe3\x80\x85\" # Gr\xc3\xb6\xc3\x9f"
           "e \xc2\xa7");
  text.append("# \xcc\xaa \xd1\x93 \xe2\xb4\xbe");
  Scenario scenario = parse_scenario(text.str());
  EXPECT_EQ(scenario.name, "Ram\xc3\xadrez \xc2\xa7 \xd1\x93 \xe3\x80\x85");
  text.set("", "name", "'''\xc2\xa7\n\xd1\x93'''");
  EXPECT_EQ(parse_scenario(text.str()).name, "\xc2\xa7\n\xd1\x93");
  text.set("", "name", "\"\"\"a \\\n  b\xc2\xa7\"\"\"");
  EXPECT_EQ(parse_scenario(text.str()).name, "a b\xc2\xa7");
  // Issue 190's input, which toml++ 3.3 cannot be given as it is: a line-ending backslash,
  // then (after the whitespace it trims) a character whose whitespace test is undefined; in
  // each of the three ranges, after spaces and after a further line.
  for (const char* character : {"\xc2\xa7", "\xe3\x80\x81", "\xef\xbb\xb7"}) {
    text.set("", "name", std::string("\"\"\"a\\\n  ") + character + "b\"\"\"");
    EXPECT_EQ(parse_scenario(text.str()).name, std::string("a") + character + "b");
    text.set("", "name", std::string("\"\"\"a\\  \r\n\n\t") + character + "\"\"\"");
    EXPECT_EQ(parse_scenario(text.str()).name, std::string("a") + character);
  }
  text.set("", "name", "'\xc2\xa7'");
  EXPECT_EQ(parse_scenario(text.str()).name, "\xc2\xa7");
  // Strings after every separator TOML has: `=` without a space, `[` and `,` in an array
  // (the recording's column names), a dotted key's `.` (`notes` is no key of a scenario:
  // refused by name, after toml++ has read it).
  text.set("", "name", "\"x\"");
  std::string glued = text.str();
  glued.replace(glued.find("name = \"x\""), 10, "name=\"\xc2\xa7\"");
  EXPECT_EQ(parse_scenario(glued).name, "\xc2\xa7");
  try {
    (void)parse_scenario("notes.\"\xc2\xa7\" = [\"\xc2\xa7\",\"\xd1\x93\"]\n" + text.str(), "u.toml");
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& error) {
    EXPECT_TRUE(Contains(error.what(), "unknown key")) << error.what();
  }
}

// Under the guard, a safety net (src/io/toml_text.cpp): toml++ never sees a character whose
// whitespace test is undefined, whatever the context, because each is replaced by a private-use
// stand-in before parsing and put back in every string and key afterwards. This checks the
// putting back; the fuzz build's toml_guard_sweep checks, under the sanitizers, that no other
// character reaches the undefined test.
TEST(ScenarioSyntaxTest, CharactersOfEveryUndefinedRangeComeBackInStringsKeysAndPositions) {
  // U+00E9, U+2C60, U+3005 and U+FEF7: one from each range, and U+00A0 (no stand-in).
  const std::string every = "\xc3\xa9 \xe2\xb1\xa0 \xe3\x80\x85 \xef\xbb\xb7 \xc2\xa0.";
  TomlText text = paper_text();
  text.set("", "name", "\"" + every + "\" # " + every);
  EXPECT_EQ(parse_scenario(text.str()).name, every);
  text.set("", "name", "[\"" + every + "\", '" + every + "']");
  try {
    (void)parse_scenario(text.str(), "u.toml");
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& error) {
    EXPECT_EQ(error.key(), "name");
    // The node kept its place: the line of `name` in the paper scenario.
    const std::string paper(paper_scenario_text());
    const auto line = std::count(paper.begin(), paper.begin() + paper.find("\nname = ") + 1, '\n') + 1;
    EXPECT_TRUE(Contains(error.what(), "(line " + std::to_string(line) + ")")) << error.what();
  }
  // A key with them, in the last table ([metrics]) after them: named as written.
  TomlText keyed = paper_text();
  keyed.set("", "name", "\"" + every + "\"");
  keyed.append("\"" + every + "\" = 1");
  const std::string document = keyed.str();
  try {
    (void)parse_scenario(document, "u.toml");
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& error) {
    EXPECT_TRUE(Contains(error.what(), every)) << error.what();
  }
  // The stand-ins themselves (U+F0000 on) are refused, with their place.
  TomlText reserved = paper_text();
  reserved.set("", "name", "\"a\xf3\xb0\x80\x80\"");
  try {
    (void)parse_scenario(reserved.str(), "u.toml");
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& error) {
    EXPECT_TRUE(Contains(error.what(), "U+F0000, a private-use character that legsync reserves"))
        << error.what();
  }
  // Their escapes: in a document that needs stand-ins, "\U000F0000" would come back as U+00A1,
  // so it is refused, naming the escape and its place; an escaped backslash before U is text.
  // Without a character that needs one, the escape is the character it names.
  TomlText escaped = paper_text();
  escaped.set("", "name", "\"" + every + "\\U000f0000\"");
  try {
    (void)parse_scenario(escaped.str(), "u.toml");
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& error) {
    EXPECT_TRUE(Contains(error.what(), "the escape \\U000F0000 names U+F0000")) << error.what();
    const std::string escaped_text = escaped.str();
    const std::size_t at = escaped_text.find("\\U000f0000");
    const auto line =
        std::count(escaped_text.begin(), escaped_text.begin() + static_cast<std::ptrdiff_t>(at), '\n') + 1;
    const std::size_t column = at - escaped_text.rfind('\n', at);
    EXPECT_TRUE(Contains(error.what(), "u.toml:" + std::to_string(line) + ":" + std::to_string(column) + ":"))
        << error.what();
  }
  escaped.set("", "name", "\"" + every + "\\\\U000F0000\"");
  EXPECT_EQ(parse_scenario(escaped.str()).name, every + "\\U000F0000");
  escaped.set("", "name", "\"\\U000F0BCA and \\U000F0BCB\"");
  EXPECT_EQ(parse_scenario(escaped.str()).name, "\xf3\xb0\xaf\x8a and \xf3\xb0\xaf\x8b");
  // A later fuzzer's input, which the guard alone let through: a key whose quoted part is a
  // space, then U+00CE. Refused by toml++ now, with the character as written.
  try {
    (void)parse_scenario("4e.' '\xc3\x8e", "u.toml");
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& error) {
    EXPECT_TRUE(Contains(error.what(), "u.toml:1:")) << error.what();
    EXPECT_TRUE(Contains(error.what(), "not valid TOML")) << error.what();
  }
}

class TemporaryDirectory {
 public:
  TemporaryDirectory() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("legsync-reader-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TemporaryDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

TEST(ScenarioFileTest, MissingFileIsRefusedNamingIt) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "legsync-no-such-dir" / "none.toml";
  try {
    (void)read_scenario_file(path);
    FAIL() << "read a file that does not exist";
  } catch (const ScenarioError& error) {
    EXPECT_TRUE(Contains(error.what(), path.string()));
    EXPECT_TRUE(Contains(error.what(), "cannot read"));
  }
}

TEST(ScenarioFileTest, DirectoryIsNotAScenarioFile) {
  // A folder given for the file must be reported as such, not read as an empty scenario
  // ("missing required table [simulation]" would send the user looking in the wrong place).
  TemporaryDirectory dir;
  try {
    (void)read_scenario_file(dir.path());
    FAIL() << "read a directory as a scenario";
  } catch (const ScenarioError& error) {
    EXPECT_EQ(error.key(), "") << error.what();
    EXPECT_TRUE(Contains(error.what(), dir.path().string()));
  }
}

TEST(ScenarioFileTest, ErrorsInAFileNameTheFile) {
  TemporaryDirectory dir;
  const std::filesystem::path file = dir.path() / "bad.toml";
  TomlText text = paper_text();
  text.set("simulation", "duration", "= 1");
  write_text(file, text.str());
  try {
    (void)read_scenario_file(file);
    FAIL() << "accepted invalid TOML";
  } catch (const ScenarioError& error) {
    EXPECT_TRUE(
        Contains(error.what(), file.string() + ":" + std::to_string(text.line_of("simulation", "duration"))));
  }
}

TEST(ScenarioFileTest, ShippedPaperFileEqualsTheEmbeddedScenario) {
  const std::filesystem::path file = LEGSYNC_TEST_DATA "/../../scenarios/paper.toml";
  std::ifstream in(file, std::ios::binary);
  ASSERT_TRUE(in) << file;
  std::ostringstream content;
  content << in.rdbuf();
  EXPECT_EQ(content.str(), paper_scenario_text());
  const Scenario scenario = read_scenario_file(file);
  EXPECT_EQ(scenario.name, "paper-circle");
  EXPECT_EQ(scenario.slave.controller.k, Vector2(1218.36, 150.44));
}

// ---------------------------------------------------------------------------------------
// Scenarios that must be accepted.
// ---------------------------------------------------------------------------------------
TEST(ScenarioAcceptTest, PaperScenarioHasTheDocumentedValues) {
  const Scenario s = parse_scenario(paper_scenario_text());
  EXPECT_EQ(s.name, "paper-circle");
  EXPECT_EQ(s.simulation.duration, 15.0);
  EXPECT_EQ(s.simulation.integrator, IntegratorKind::dopri5);
  EXPECT_EQ(s.simulation.rtol, 1e-3);
  EXPECT_EQ(s.simulation.atol, 1e-6);
  EXPECT_EQ(s.simulation.max_step, 0.01);
  EXPECT_FALSE(s.simulation.step.has_value());
  EXPECT_EQ(s.simulation.output_dt, 0.001);

  EXPECT_EQ(std::get<CirclePath>(s.trajectory).center, Vector2(0.5, -1.0));
  EXPECT_EQ(std::get<CirclePath>(s.trajectory).radius, 0.4);
  EXPECT_EQ(std::get<CirclePath>(s.trajectory).omega, std::numbers::pi / 5.0);
  EXPECT_EQ(std::get<CirclePath>(s.trajectory).phase, std::numbers::pi);
  EXPECT_EQ(std::get<CirclePath>(s.trajectory).knee, 1);
  EXPECT_EQ(s.sync.mode, SyncMode::phase);
  EXPECT_FALSE(s.sync.period.has_value());
  EXPECT_EQ(s.sync_tolerance, 0.01);

  ASSERT_TRUE(s.master.leg.physical().has_value());
  const PhysicalLegParameters& m = *s.master.leg.physical();
  EXPECT_EQ(m.m1, 1.0);
  EXPECT_EQ(m.l1, 1.0);
  EXPECT_EQ(m.lc1, 0.5);
  EXPECT_EQ(m.I1, 1.0 / 12.0);
  EXPECT_EQ(m.me, 3.0);
  EXPECT_EQ(m.lce, 1.0);
  EXPECT_EQ(m.Ie, 0.4);
  EXPECT_EQ(m.delta_e, 0.0);
  EXPECT_EQ(m.l2, 1.0);
  ASSERT_TRUE(s.slave.leg.physical().has_value());
  const PhysicalLegParameters& sl = *s.slave.leg.physical();
  EXPECT_EQ(sl.m1, 2.2);
  EXPECT_EQ(sl.l1, 0.9);
  EXPECT_EQ(sl.me, 7.75);
  EXPECT_EQ(sl.l2, 0.9);

  for (const LegSetup* leg : {&s.master, &s.slave}) {
    EXPECT_EQ(leg->controller.lambda, Vector2(5.0, 5.0));
    EXPECT_EQ(leg->controller.switching, Switching::saturation);
    EXPECT_EQ(leg->controller.boundary_layer, 0.05);
    EXPECT_EQ(leg->controller.gain, GainType::constant);
    EXPECT_FALSE(leg->bounds_given);  // no pbar/xi in the file
    EXPECT_EQ(leg->initial_dq, Vector2(0.0, 0.0));
  }
  EXPECT_EQ(s.master.controller.k, Vector2(127.25, 42.67));
  EXPECT_EQ(s.slave.controller.k, Vector2(1218.36, 150.44));
  EXPECT_EQ(s.master.initial_q, Vector2(-std::numbers::pi / 2, std::numbers::pi / 2));
  EXPECT_EQ(s.slave.initial_q, Vector2(-1.4707963267948966, std::numbers::pi / 2));

  // The paper scenario is meant without second thoughts: no warnings.
  EXPECT_TRUE(validate(s).empty());
  // paper_scenario() is the same parse.
  EXPECT_EQ(paper_scenario().slave.controller.k, s.slave.controller.k);
}

TEST(ScenarioAcceptTest, IntegersAreAcceptedAsNumbers) {
  // `duration = 15` is a TOML integer; the contract's "number" includes it.
  TomlText text = paper_text();
  text.set("simulation", "duration", "15")
      .set("trajectory", "center", "[0, -1]")
      .set("slave.controller", "k", "[1218, 150]")
      .set("master.leg", "m1", "1");
  const Scenario s = parse_scenario(text.str());
  EXPECT_EQ(s.simulation.duration, 15.0);
  EXPECT_EQ(std::get<CirclePath>(s.trajectory).center, Vector2(0.0, -1.0));
  EXPECT_EQ(s.slave.controller.k, Vector2(1218.0, 150.0));
  EXPECT_EQ(s.master.leg.physical()->m1, 1.0);
  EXPECT_EQ(std::get<CirclePath>(s.trajectory).knee, 1);
}

TEST(ScenarioAcceptTest, KneeMinusOneSelectsTheOtherBranch) {
  TomlText text = paper_text();
  text.set("trajectory", "knee", "-1");
  EXPECT_EQ(std::get<CirclePath>(parse_scenario(text.str()).trajectory).knee, -1);
}

TEST(ScenarioAcceptTest, BaseFormLegGivesTheSameBaseParameters) {
  const Scenario paper = paper_scenario();
  TomlText text = paper_text();
  use_base_form(text, "master");
  const Scenario s = parse_scenario(text.str());
  EXPECT_FALSE(s.master.leg.physical().has_value());  // given in base form
  const BaseLegParameters& b = s.master.leg.base();
  const BaseLegParameters& expected = paper.master.leg.base();
  // Printed with 17 digits, the numbers survive the round trip exactly.
  EXPECT_EQ(b.alpha, expected.alpha);
  EXPECT_EQ(b.beta, expected.beta);
  EXPECT_EQ(b.epsilon, expected.epsilon);
  EXPECT_EQ(b.eta, expected.eta);
  EXPECT_EQ(b.rho1, expected.rho1);
  EXPECT_EQ(b.rho2, expected.rho2);
  EXPECT_EQ(b.l1, expected.l1);
  EXPECT_EQ(b.l2, expected.l2);
  // And they are MODEL.md's values for the paper's master (p_m = [6.7333, 3.4, 3, 0]).
  EXPECT_NEAR(b.alpha, 1.0 / 12.0 + 0.25 + 0.4 + 3.0 + 3.0, 1e-12);
  EXPECT_NEAR(b.beta, 3.4, 1e-12);
  EXPECT_NEAR(b.epsilon, 3.0, 1e-12);
  EXPECT_NEAR(b.eta, 0.0, 1e-12);
  EXPECT_NEAR(b.rho1, 0.5 - 1.0 / 12.0 - 0.25, 1e-12);
  EXPECT_NEAR(b.rho2, 9.81, 1e-12);
  // The rest of the scenario is untouched.
  EXPECT_EQ(s.master.controller.k, paper.master.controller.k);
}

TEST(ScenarioAcceptTest, Rk4WithStep) {
  TomlText text = paper_text();
  text.set("simulation", "integrator", "\"rk4\"")
      .remove("simulation", "rtol")
      .remove("simulation", "atol")
      .remove("simulation", "max_step")
      .add("simulation", "step = 0.0005");
  const Scenario s = parse_scenario(text.str());
  EXPECT_EQ(s.simulation.integrator, IntegratorKind::rk4);
  EXPECT_EQ(s.simulation.step, 0.0005);
  EXPECT_FALSE(s.simulation.rtol.has_value());
  EXPECT_TRUE(validate(s).empty());
}

TEST(ScenarioAcceptTest, KeysTheIntegratorIgnoresGiveWarnings) {
  {
    TomlText text = paper_text();
    text.add("simulation", "step = 0.001");  // dopri5 is adaptive
    const std::vector<std::string> warnings = validate(parse_scenario(text.str()));
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_TRUE(Contains(warnings[0], "simulation.step"));
  }
  {
    TomlText text = paper_text();
    text.set("simulation", "integrator", "\"rk4\"").add("simulation", "step = 0.001");  // rtol, atol stay
    const std::vector<std::string> warnings = validate(parse_scenario(text.str()));
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_TRUE(Contains(warnings[0], "rtol"));
  }
}

TEST(ScenarioAcceptTest, RegressorGainWithPbarAndXi) {
  TomlText text = paper_text();
  use_regressor_gain(text, "slave");
  const Scenario s = parse_scenario(text.str());
  const SlidingModeParameters& c = s.slave.controller;
  EXPECT_EQ(c.gain, GainType::regressor);
  EXPECT_EQ(c.pbar, Vector4(14.5471, 7.2108, 6.7775, 0.5));
  EXPECT_EQ(c.xi, 0.1);
  EXPECT_TRUE(s.slave.bounds_given);
  EXPECT_FALSE(s.master.bounds_given);
  // pbar = |p_s| + 0.5 bounds |p_s| = [14.05, 6.71, 6.28, 0]: no warning.
  EXPECT_TRUE(validate(s).empty());
}

TEST(ScenarioAcceptTest, PrintedPbarOfThePaperWarnsNamingErratum6) {
  // The paper prints pbar_s = [6.2, 3.06, 2.6, 0], below the slave's |p_s| = [14.05, 6.71,
  // 6.28, 0] (MODEL.md erratum 6): allowed, but eq. 28 no longer guarantees sliding.
  TomlText text = paper_text();
  use_regressor_gain(text, "slave");
  text.set("slave.controller", "pbar", "[6.2, 3.06, 2.6, 0.0]");
  const Scenario s = parse_scenario(text.str());  // a warning, not a refusal
  const std::vector<std::string> warnings = validate(s);
  ASSERT_EQ(warnings.size(), 3u);  // alpha, beta and epsilon; eta = 0 is bounded by 0
  for (const std::string& w : warnings) EXPECT_TRUE(Contains(w, "erratum 6"));
  EXPECT_TRUE(Contains(warnings[0], "slave.controller.pbar[0]"));
  EXPECT_TRUE(Contains(warnings[1], "slave.controller.pbar[1]"));
  EXPECT_TRUE(Contains(warnings[2], "slave.controller.pbar[2]"));
}

TEST(ScenarioAcceptTest, ConstantGainWithBoundsRecordsThem) {
  // A constant gain may carry the bounds eq. 28 was designed with (for `legsync check`).
  TomlText text = paper_text();
  text.add("master.controller", "pbar = [7.2333, 3.9, 3.5, 0.5]").add("master.controller", "xi = 0.1");
  const Scenario s = parse_scenario(text.str());
  EXPECT_EQ(s.master.controller.gain, GainType::constant);
  EXPECT_TRUE(s.master.bounds_given);
  EXPECT_EQ(s.master.controller.pbar, Vector4(7.2333, 3.9, 3.5, 0.5));
}

TEST(ScenarioAcceptTest, SignSwitchingNeedsNoBoundaryLayer) {
  TomlText text = paper_text();
  text.set("master.controller", "switching", "\"sign\"").remove("master.controller", "boundary_layer");
  EXPECT_EQ(parse_scenario(text.str()).master.controller.switching, Switching::sign);
}

TEST(ScenarioAcceptTest, OptionalKeysMayBeOmitted) {
  // max_step, sync.period and the whole [metrics] table are optional.
  TomlText text = paper_text();
  text.remove("simulation", "max_step").remove_table("metrics");
  const Scenario s = parse_scenario(text.str());
  EXPECT_FALSE(s.simulation.max_step.has_value());
  EXPECT_EQ(s.sync_tolerance, 0.01);  // SCENARIO.md's default
}

TEST(ScenarioAcceptTest, AntiPhaseTakesTheGivenOrTheTrajectorysPeriod) {
  TomlText text = paper_text();
  text.set("sync", "mode", "\"anti-phase\"");
  const Scenario own = parse_scenario(text.str());
  EXPECT_EQ(own.sync.mode, SyncMode::anti_phase);
  EXPECT_NEAR(own.period(), 10.0, 1e-12);  // 2 pi / (pi / 5)
  EXPECT_NEAR(own.delay(), 5.0, 1e-12);
  text.add("sync", "period = 4.0").set("trajectory", "omega", "0.0");
  const Scenario given = parse_scenario(text.str());
  EXPECT_EQ(given.sync.period, 4.0);
  EXPECT_EQ(given.delay(), 2.0);
}

TEST(ScenarioAcceptTest, CommentsAndKeyOrderDoNotMatter) {
  TomlText text = paper_text();
  text.remove("simulation", "duration").add("simulation", "# shorter\n  duration=1.0  # s");
  EXPECT_EQ(parse_scenario(text.str()).simulation.duration, 1.0);
}

}  // namespace
}  // namespace legsync
