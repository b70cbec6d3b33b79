#include "legsync/sweep/sweep_spec.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include "io/scenario_document.hpp"
#include "io/toml_text.hpp"
#include "legsync/io/scenario_reader.hpp"
#include "sweep/sweep_detail.hpp"
#include "sweep/toml_keys.hpp"

namespace legsync {
namespace {

using sweep_detail::KeyError;

std::string where(const toml::node& node) {
  const toml::source_position begin = node.source().begin;
  if (!begin) return "";
  return " (line " + std::to_string(begin.line) + ")";
}

std::string number_text(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

/// One table of the spec being read: its dotted path and strict accessors.
class SpecTable {
 public:
  SpecTable(const toml::table& table, std::string path) : table_(table), path_(std::move(path)) {}

  [[nodiscard]] std::string key(std::string_view name) const {
    return path_.empty() ? std::string(name) : path_ + "." + std::string(name);
  }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  [[nodiscard]] const toml::table& table() const noexcept { return table_; }
  [[nodiscard]] bool has(std::string_view name) const { return table_.contains(name); }

  void allow_only(std::initializer_list<std::string_view> allowed) const {
    const std::set<std::string_view> names(allowed);
    for (const auto& [name, node] : table_) {
      if (names.count(name.str()) == 0) {
        std::string list;
        for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        throw SweepSpecError(key(name.str()), "unknown key (allowed here: " + list + ")" + where(node));
      }
    }
  }

  [[nodiscard]] const toml::node& require(std::string_view name, std::string_view expected) const {
    const toml::node* node = table_.get(name);
    if (node == nullptr) {
      throw SweepSpecError(key(name), "missing required key (expected " + std::string(expected) + ")");
    }
    return *node;
  }

  [[nodiscard]] std::string string(std::string_view name) const {
    const toml::node& node = require(name, "a string");
    if (!node.is_string()) fail(name, node, "expected a string, got " + toml_type_name(node));
    return node.as_string()->get();
  }
  [[nodiscard]] std::optional<std::string> optional_string(std::string_view name) const {
    if (!has(name)) return std::nullopt;
    return string(name);
  }
  [[nodiscard]] std::string choice(std::string_view name, std::initializer_list<std::string_view> choices,
                                   std::optional<std::string_view> fallback = std::nullopt) const {
    std::string list;
    for (std::string_view c : choices) list += (list.empty() ? "\"" : " | \"") + std::string(c) + "\"";
    if (!has(name)) {
      if (fallback) return std::string(*fallback);
      throw SweepSpecError(key(name), "missing required key (expected " + list + ")");
    }
    const toml::node& node = *table_.get(name);
    if (!node.is_string()) fail(name, node, "expected " + list + ", got " + toml_type_name(node));
    const std::string value = node.as_string()->get();
    for (std::string_view c : choices) {
      if (value == c) return value;
    }
    fail(name, node, "got \"" + value + "\", expected " + list);
  }

  [[nodiscard]] double number(std::string_view name) const {
    const toml::node& node = require(name, "a number");
    return as_number(node, name);
  }

  /// A TOML integer in [low, high].
  [[nodiscard]] std::int64_t integer(std::string_view name, std::int64_t low, std::int64_t high) const {
    const std::string expected = "a whole number from " + std::to_string(low) + " to " + std::to_string(high);
    const toml::node& node = require(name, expected);
    const auto* integer = node.as_integer();
    if (integer == nullptr) fail(name, node, "expected " + expected + ", got " + toml_type_name(node));
    const std::int64_t value = integer->get();
    if (value < low || value > high)
      fail(name, node, "got " + std::to_string(value) + ", expected " + expected);
    return value;
  }

  [[nodiscard]] std::vector<double> numbers(std::string_view name) const {
    const toml::node& node = require(name, "an array of numbers");
    const toml::array* array = node.as_array();
    if (array == nullptr) fail(name, node, "expected an array of numbers, got " + toml_type_name(node));
    if (array->empty()) fail(name, node, "expected at least one value, got an empty array");
    std::vector<double> values;
    for (std::size_t i = 0; i < array->size(); ++i) {
      values.push_back(as_number(*array->get(i), std::string(name) + "[" + std::to_string(i) + "]"));
    }
    return values;
  }

  [[nodiscard]] SpecTable subtable(std::string_view name, bool required) const {
    static const toml::table empty;
    const toml::node* node = table_.get(name);
    if (node == nullptr) {
      if (required) throw SweepSpecError(key(name), "missing required table [" + key(name) + "]");
      return {empty, key(name)};
    }
    if (!node->is_table()) fail(name, *node, "expected a table, got " + toml_type_name(*node));
    return {*node->as_table(), key(name)};
  }

  [[noreturn]] void fail(std::string_view name, const toml::node& node, const std::string& message) const {
    throw SweepSpecError(key(name), message + where(node));
  }

 private:
  [[nodiscard]] double as_number(const toml::node& node, std::string_view name) const {
    const std::optional<double> value = toml_number(node);
    if (!value) fail(name, node, "expected a number, got " + toml_type_name(node));
    if (!std::isfinite(*value)) fail(name, node, "expected a finite number, got " + number_text(*value));
    return *value;
  }

  const toml::table& table_;
  std::string path_;
};

/// The [fixed] table as dotted keys: nested tables (`simulation.duration = 5.0`) and quoted
/// dotted keys (`"slave.controller.k[0]" = 1000.0`) alike.
void flatten(const toml::table& table, const std::string& prefix, std::vector<SweepSetting>& out,
             std::vector<const toml::node*>& nodes) {
  for (const auto& [name, node] : table) {
    const std::string key = prefix.empty() ? std::string(name.str()) : prefix + "." + std::string(name.str());
    if (const toml::table* child = node.as_table()) {
      flatten(*child, key, out, nodes);
      continue;
    }
    std::ostringstream text;
    node.visit([&](const auto& value) { text << value; });
    out.push_back({key, text.str()});
    nodes.push_back(&node);
  }
}

/// The canonical spelling of a scenario key ("k[00]" -> "k[0]").
std::string canonical(std::string_view key) {
  std::string text;
  for (const sweep_detail::KeyStep& step : sweep_detail::parse_key(key)) {
    if (step.name.empty()) {
      // Appended piece by piece: GCC 12's -Wrestrict misfires on "[" + std::string.
      text += '[';
      text += std::to_string(step.index);
      text += ']';
    } else {
      if (!text.empty()) text += '.';
      text += step.name;
    }
  }
  return text;
}

Spacing read_spacing(const SpecTable& t) {
  return t.choice("spacing", {"linear", "log"}, "linear") == "log" ? Spacing::logarithmic : Spacing::linear;
}

/// count values from a to b (both exactly), equally spaced or in equal ratios.
std::vector<double> spread(double a, double b, std::size_t count, Spacing spacing) {
  std::vector<double> values(count);
  const double last = static_cast<double>(count - 1);
  for (std::size_t k = 0; k < count; ++k) {
    const double f = static_cast<double>(k) / last;
    values[k] = spacing == Spacing::linear ? a + (b - a) * f
                                           : std::exp(std::log(a) + (std::log(b) - std::log(a)) * f);
  }
  values.front() = a;
  values.back() = b;
  return values;
}

void read_grid_parameter(const SpecTable& t, SweepParameter& p) {
  for (std::string_view lhs_only : {"min", "max"}) {
    if (t.has(lhs_only)) {
      t.fail(lhs_only, *t.table().get(lhs_only),
             "is a latin-hypercube key (a grid parameter takes `values`, `start`/`stop`/`count` or "
             "`relative`/`count`)");
    }
  }
  t.allow_only({"key", "values", "start", "stop", "count", "relative", "spacing"});
  const bool listed = t.has("values");
  const bool ranged = t.has("start") || t.has("stop");
  const bool relative = t.has("relative");
  if (static_cast<int>(listed) + static_cast<int>(ranged) + static_cast<int>(relative) != 1) {
    throw SweepSpecError(t.path(),
                         "give exactly one of `values = [...]`, `start`, `stop` and `count`, or "
                         "`relative` and `count` (a grid parameter)");
  }
  if (listed) {
    for (std::string_view other : {"count", "spacing"}) {
      if (t.has(other))
        t.fail(other, *t.table().get(other), "does not go with `values` (the values are listed)");
    }
    p.values = t.numbers("values");
    if (p.values.size() > kMaxSweepCases) {
      throw SweepSpecError(t.key("values"), "at most " + std::to_string(kMaxSweepCases) + " values");
    }
    return;
  }
  const auto count =
      static_cast<std::size_t>(t.integer("count", 2, static_cast<std::int64_t>(kMaxSweepCases)));
  if (ranged) {
    const double start = t.number("start");
    const double stop = t.number("stop");
    p.spacing = read_spacing(t);
    if (start == stop) {
      throw SweepSpecError(t.key("stop"),
                           "equals start (" + number_text(start) + "): a range needs two ends");
    }
    if (p.spacing == Spacing::logarithmic && !(start > 0.0 && stop > 0.0)) {
      throw SweepSpecError(t.key("spacing"), "\"log\" needs start > 0 and stop > 0, got " +
                                                 number_text(start) + " and " + number_text(stop));
    }
    p.values = spread(start, stop, count, p.spacing);
    return;
  }
  if (t.has("spacing"))
    t.fail("spacing", *t.table().get("spacing"), "goes with start and stop, not relative");
  const double r = t.number("relative");
  if (!(r > 0.0))
    throw SweepSpecError(t.key("relative"), "got " + number_text(r) + ", expected > 0 (0.3 is +-30 %)");
  if (p.base_value == 0.0) {
    throw SweepSpecError(
        t.key("relative"),
        "the base value of " + p.key + " is 0, so a range relative to it is empty; give start and stop");
  }
  // base (1 + r (2k - (n - 1)) / (n - 1)): the ends are base (1 -+ r) and, for an odd count,
  // the middle value is the base value exactly.
  p.values.resize(count);
  const double last = static_cast<double>(count - 1);
  for (std::size_t k = 0; k < count; ++k) {
    p.values[k] = p.base_value * (1.0 + r * (2.0 * static_cast<double>(k) - last) / last);
  }
}

void read_lhs_parameter(const SpecTable& t, SweepParameter& p) {
  for (std::string_view grid_only : {"values", "start", "stop", "count"}) {
    if (t.has(grid_only)) {
      t.fail(grid_only, *t.table().get(grid_only),
             "is a grid key (a latin-hypercube parameter takes `min` and `max`, or `relative`)");
    }
  }
  t.allow_only({"key", "min", "max", "relative", "spacing"});
  const bool ranged = t.has("min") || t.has("max");
  const bool relative = t.has("relative");
  if (ranged == relative) {
    throw SweepSpecError(t.path(),
                         "give exactly one of `min` and `max`, or `relative` (a latin-hypercube "
                         "parameter)");
  }
  if (ranged) {
    p.min = t.number("min");
    p.max = t.number("max");
    p.spacing = read_spacing(t);
    if (!(p.min < p.max)) {
      throw SweepSpecError(t.key("max"),
                           "got " + number_text(p.max) + ", expected > min (" + number_text(p.min) + ")");
    }
    if (p.spacing == Spacing::logarithmic && !(p.min > 0.0)) {
      throw SweepSpecError(t.key("spacing"), "\"log\" needs min > 0, got " + number_text(p.min));
    }
    return;
  }
  if (t.has("spacing")) t.fail("spacing", *t.table().get("spacing"), "goes with min and max, not relative");
  const double r = t.number("relative");
  if (!(r > 0.0))
    throw SweepSpecError(t.key("relative"), "got " + number_text(r) + ", expected > 0 (0.3 is +-30 %)");
  if (p.base_value == 0.0) {
    throw SweepSpecError(
        t.key("relative"),
        "the base value of " + p.key + " is 0, so a range relative to it is empty; give min and max");
  }
  p.min = std::min(p.base_value * (1.0 - r), p.base_value * (1.0 + r));
  p.max = std::max(p.base_value * (1.0 - r), p.base_value * (1.0 + r));
}

std::string read_text_file(const std::filesystem::path& path, const std::string& what,
                           const std::string& key) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw SweepSpecError(key, "cannot read the " + what + " " + path.string() + ": it is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SweepSpecError(key, "cannot read the " + what + " " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SweepSpecError(key, "cannot read the " + what + " " + path.string());
  return text.str();
}

}  // namespace

namespace sweep_detail {

std::string spec_hash(std::string_view text, std::string_view base_text) {
  // FNV-1a, 64 bits, over both texts with their lengths (so no two pairs of texts join alike).
  std::uint64_t h = 14695981039346656037ULL;
  const auto feed = [&](std::string_view bytes) {
    for (const char c : bytes) {
      h ^= static_cast<unsigned char>(c);
      h *= 1099511628211ULL;
    }
  };
  feed("legsync sweep spec\n");
  feed(std::to_string(text.size()) + "\n");
  feed(text);
  feed(std::to_string(base_text.size()) + "\n");
  feed(base_text);
  std::array<char, 17> hex{};
  std::snprintf(hex.data(), hex.size(), "%016llx", static_cast<unsigned long long>(h));
  return hex.data();
}

toml::table case_base_document(const SweepSpec& spec) {
  toml::table document =
      parse_scenario_document(spec.base_text, spec.base_path.empty() ? "paper" : spec.base_path.string());
  for (const SweepSetting& setting : spec.fixed) {
    toml::table value = parse_toml_text("value = " + setting.value, "fixed." + setting.key);
    set_node(document, setting.key, *value.get("value"));
  }
  return document;
}

}  // namespace sweep_detail

SweepSpec parse_sweep_spec(std::string_view text, const std::filesystem::path& source) {
  toml::table document;
  try {
    document = parse_toml_text(text, source.string());
  } catch (const TomlSyntaxError& error) {
    throw SweepSpecError("", error.what());
  }
  const SpecTable root(document, "");
  root.allow_only({"name", "base", "fixed", "design", "parameters", "figures"});

  SweepSpec spec;
  spec.source = source;
  spec.text = std::string(text);
  spec.name = root.optional_string("name").value_or(source.stem().string());

  // The base scenario.
  spec.base = root.string("base");
  if (spec.base == "paper") {
    spec.base_text = std::string(paper_scenario_text());
  } else {
    if (spec.base.empty()) throw SweepSpecError("base", "expected \"paper\" or a scenario file, got \"\"");
    const std::filesystem::path written(spec.base);
    spec.base_path = written.is_absolute() ? written : source.parent_path() / written;
    spec.base_text = read_text_file(spec.base_path, "base scenario", "base");
  }
  toml::table base;
  try {
    base =
        parse_scenario_document(spec.base_text, spec.base_path.empty() ? "paper" : spec.base_path.string());
  } catch (const ScenarioError& error) {
    throw SweepSpecError("base", error.what());
  }

  // Settings for every case: each key must be the base scenario's.
  const SpecTable fixed = root.subtable("fixed", false);
  std::vector<const toml::node*> fixed_nodes;
  flatten(fixed.table(), "", spec.fixed, fixed_nodes);
  std::set<std::string> fixed_keys;
  for (std::size_t i = 0; i < spec.fixed.size(); ++i) {
    SweepSetting& setting = spec.fixed[i];
    const std::string spec_key = "fixed." + setting.key;
    try {
      setting.key = canonical(setting.key);
      sweep_detail::set_node(base, setting.key, *fixed_nodes[i]);
    } catch (const KeyError& error) {
      throw SweepSpecError(spec_key, error.what() + where(*fixed_nodes[i]));
    }
    if (!fixed_keys.insert(setting.key).second) {
      throw SweepSpecError(spec_key, "is given twice (as " + setting.key + ")");
    }
  }
  try {
    const Scenario fixed_base = scenario_from_document(base, spec.base_path.parent_path());
    const RecordedPath* recorded = recorded_path(fixed_base);
    spec.compares_other_leg = recorded != nullptr && recorded->other_leg.has_value();
  } catch (const ScenarioError& error) {
    throw SweepSpecError(spec.fixed.empty() ? "base" : "fixed",
                         std::string(spec.fixed.empty() ? "the base scenario"
                                                        : "the base scenario with the fixed "
                                                          "settings") +
                             " is not valid: " + error.what());
  }

  // The design.
  const SpecTable design = root.subtable("design", true);
  const std::string type = design.choice("type", {"grid", "latin-hypercube"});
  spec.design = type == "grid" ? SweepDesign::grid : SweepDesign::latin_hypercube;
  if (spec.design == SweepDesign::grid) {
    design.allow_only({"type"});
  } else {
    design.allow_only({"type", "samples", "seed"});
    spec.samples =
        static_cast<std::size_t>(design.integer("samples", 1, static_cast<std::int64_t>(kMaxSweepCases)));
    spec.seed =
        static_cast<std::uint64_t>(design.integer("seed", 0, std::numeric_limits<std::int64_t>::max()));
  }

  // The parameters.
  const toml::node& list = root.require("parameters", "an array of tables [[parameters]]");
  const toml::array* parameters = list.as_array();
  if (parameters == nullptr || !parameters->is_array_of_tables() || parameters->empty()) {
    throw SweepSpecError(
        "parameters",
        "expected one or more [[parameters]] tables, got " +
            (parameters != nullptr && parameters->empty() ? std::string("none") : toml_type_name(list)) +
            where(list));
  }
  std::set<std::string> swept;
  for (std::size_t i = 0; i < parameters->size(); ++i) {
    const SpecTable t(*parameters->get(i)->as_table(), "parameters[" + std::to_string(i) + "]");
    SweepParameter p;
    const std::string written = t.string("key");
    try {
      p.key = canonical(written);
      const toml::node& node = sweep_detail::find_node(base, p.key);
      const std::optional<double> base_value = toml_number(node);
      if (!base_value) {
        throw KeyError(p.key + " is " + toml_type_name(node) +
                       " in the base scenario; a swept parameter is a number");
      }
      p.base_value = *base_value;
    } catch (const KeyError& error) {
      throw SweepSpecError(t.key("key"),
                           "\"" + written + "\": " + error.what() + where(*t.table().get("key")));
    }
    if (fixed_keys.count(p.key) != 0) {
      throw SweepSpecError(t.key("key"), p.key + " is also in [fixed]; a key is either fixed or swept");
    }
    if (!swept.insert(p.key).second) throw SweepSpecError(t.key("key"), p.key + " is swept twice");
    if (spec.design == SweepDesign::grid) {
      read_grid_parameter(t, p);
    } else {
      read_lhs_parameter(t, p);
    }
    spec.parameters.push_back(std::move(p));
  }

  const SpecTable figures = root.subtable("figures", false);
  figures.allow_only({"sync_time"});
  const std::string measure = figures.choice("sync_time", {"max", "joint1", "joint2"}, "max");
  spec.figure_sync_time = measure == "max"      ? SyncTimeMeasure::max
                          : measure == "joint1" ? SyncTimeMeasure::joint1
                                                : SyncTimeMeasure::joint2;

  spec.hash = sweep_detail::spec_hash(spec.text, spec.base_text);
  return spec;
}

SweepSpec read_sweep_spec(const std::filesystem::path& path) {
  return parse_sweep_spec(read_text_file(path, "sweep spec", ""), path);
}

std::string_view to_string(SweepDesign design) noexcept {
  return design == SweepDesign::grid ? "grid" : "latin-hypercube";
}

std::string_view to_string(SyncTimeMeasure measure) noexcept {
  switch (measure) {
    case SyncTimeMeasure::joint1:
      return "joint1";
    case SyncTimeMeasure::joint2:
      return "joint2";
    default:
      return "max";
  }
}

}  // namespace legsync
