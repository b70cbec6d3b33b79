#include "legsync/io/scenario_reader.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "io/scenario_document.hpp"
#include "io/toml_text.hpp"

namespace legsync {

std::string toml_type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

namespace {

/// One TOML table being read: its dotted path, and the keys it allows.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string path) : table_(table), path_(std::move(path)) {}

  [[nodiscard]] std::string key(std::string_view name) const {
    return path_.empty() ? std::string(name) : path_ + "." + std::string(name);
  }

  /// Refuses any key not in `allowed`.
  void allow_only(std::initializer_list<std::string_view> allowed) const {
    const std::set<std::string_view> names(allowed);
    for (const auto& [name, node] : table_) {
      if (names.count(name.str()) == 0) {
        std::string list;
        for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(key(name.str()), node, "unknown key (allowed here: " + list + ")");
      }
    }
  }

  /// The table's own dotted path, e.g. "master.leg".
  [[nodiscard]] const std::string& path() const { return path_; }

  [[nodiscard]] bool has(std::string_view name) const { return table_.contains(name); }

  [[nodiscard]] const toml::node& require(std::string_view name, std::string_view expected) const {
    const toml::node* node = table_.get(name);
    if (node == nullptr) {
      throw ScenarioError(key(name),
                          "missing required key (expected " + std::string(expected) + ")" + where(table_));
    }
    return *node;
  }

  [[nodiscard]] TableReader table(std::string_view name, bool required = true) const {
    static const toml::table empty;
    const toml::node* node = table_.get(name);
    if (node == nullptr) {
      if (required) throw ScenarioError(key(name), "missing required table [" + key(name) + "]");
      return {empty, key(name)};
    }
    if (!node->is_table()) fail(key(name), *node, "expected a table, got " + toml_type_name(*node));
    return {*node->as_table(), key(name)};
  }

  [[nodiscard]] double number(std::string_view name) const {
    return as_number(require(name, "a number"), key(name));
  }
  [[nodiscard]] std::optional<double> optional_number(std::string_view name) const {
    if (!has(name)) return std::nullopt;
    return number(name);
  }

  [[nodiscard]] std::string string(std::string_view name,
                                   std::initializer_list<std::string_view> choices) const {
    std::string list;
    for (std::string_view c : choices) list += (list.empty() ? "\"" : " | \"") + std::string(c) + "\"";
    const toml::node& node = require(name, list);
    if (!node.is_string()) fail(key(name), node, "expected " + list + ", got " + toml_type_name(node));
    const std::string value = node.as_string()->get();
    for (std::string_view c : choices) {
      if (value == c) return value;
    }
    fail(key(name), node, "got \"" + value + "\", expected " + list);
  }

  [[nodiscard]] std::string optional_string(std::string_view name, const std::string& fallback) const {
    const toml::node* node = table_.get(name);
    if (node == nullptr) return fallback;
    if (!node->is_string()) fail(key(name), *node, "expected a string, got " + toml_type_name(*node));
    return node->as_string()->get();
  }

  /// An array of N strings.
  template <std::size_t N>
  [[nodiscard]] std::array<std::string, N> strings(std::string_view name) const {
    const std::string expected = "an array of " + std::to_string(N) + " strings";
    const toml::node& node = require(name, expected);
    const toml::array* array = node.as_array();
    if (array == nullptr) fail(key(name), node, "expected " + expected + ", got " + toml_type_name(node));
    if (array->size() != N) {
      fail(key(name), node, "expected " + expected + ", got " + std::to_string(array->size()) + " elements");
    }
    std::array<std::string, N> values;
    for (std::size_t i = 0; i < N; ++i) {
      const toml::node& element = (*array)[i];
      const std::string element_key = key(name) + "[" + std::to_string(i) + "]";
      if (!element.is_string())
        fail(element_key, element, "expected a string, got " + toml_type_name(element));
      values[i] = element.as_string()->get();
      if (values[i].empty()) fail(element_key, element, "expected a column name, got an empty string");
    }
    return values;
  }

  template <int N>
  [[nodiscard]] Eigen::Matrix<double, N, 1> numbers(std::string_view name) const {
    const std::string expected = "an array of " + std::to_string(N) + " numbers";
    const toml::node& node = require(name, expected);
    const toml::array* array = node.as_array();
    if (array == nullptr) fail(key(name), node, "expected " + expected + ", got " + toml_type_name(node));
    if (array->size() != static_cast<std::size_t>(N)) {
      fail(key(name), node, "expected " + expected + ", got " + std::to_string(array->size()) + " elements");
    }
    Eigen::Matrix<double, N, 1> values;
    for (int i = 0; i < N; ++i)
      values[i] = as_number((*array)[static_cast<std::size_t>(i)], key(name) + "[" + std::to_string(i) + "]");
    return values;
  }

  [[noreturn]] static void fail(const std::string& key, const toml::node& node, const std::string& message) {
    throw ScenarioError(key, message + where(node));
  }

 private:
  static std::string where(const toml::node& node) {
    const toml::source_position begin = node.source().begin;
    if (!begin) return "";
    return " (line " + std::to_string(begin.line) + ")";
  }

  static double as_number(const toml::node& node, const std::string& key) {
    const std::optional<double> value = toml_number(node);
    if (!value) fail(key, node, "expected a number, got " + toml_type_name(node));
    if (!std::isfinite(*value)) fail(key, node, "expected a finite number, got " + std::to_string(*value));
    return *value;
  }

  const toml::table& table_;
  std::string path_;
};

void range(bool ok, const TableReader& t, std::string_view name, const std::string& expected, double value) {
  if (ok) return;
  std::ostringstream out;
  out.precision(17);
  out << "got " << value << ", expected " << expected;
  throw ScenarioError(t.key(name), out.str());
}

LegModel read_leg(const TableReader& t) {
  static constexpr std::string_view physical_only[] = {"m1", "lc1", "I1", "me", "lce", "Ie", "delta_e"};
  static constexpr std::string_view base_only[] = {"alpha", "beta", "epsilon", "eta", "rho1", "rho2"};
  t.allow_only({"m1", "l1", "lc1", "I1", "me", "lce", "Ie", "delta_e", "l2", "alpha", "beta", "epsilon",
                "eta", "rho1", "rho2"});
  std::string physical_given, base_given;
  for (std::string_view k : physical_only) {
    if (t.has(k)) physical_given += (physical_given.empty() ? "" : ", ") + std::string(k);
  }
  for (std::string_view k : base_only) {
    if (t.has(k)) base_given += (base_given.empty() ? "" : ", ") + std::string(k);
  }
  if (!physical_given.empty() && !base_given.empty()) {
    throw ScenarioError(t.path(), "gives keys of both forms: physical (" + physical_given + ") and base (" +
                                      base_given +
                                      "); use one of `m1 l1 lc1 I1 me lce Ie delta_e l2` or "
                                      "`alpha beta epsilon eta rho1 rho2 l1 l2`");
  }
  try {
    if (!base_given.empty()) {
      BaseLegParameters base;
      base.alpha = t.number("alpha");
      base.beta = t.number("beta");
      base.epsilon = t.number("epsilon");
      base.eta = t.number("eta");
      base.rho1 = t.number("rho1");
      base.rho2 = t.number("rho2");
      base.l1 = t.number("l1");
      base.l2 = t.number("l2");
      return LegModel::from_base(base);
    }
    PhysicalLegParameters leg;
    leg.m1 = t.number("m1");
    leg.l1 = t.number("l1");
    leg.lc1 = t.number("lc1");
    leg.I1 = t.number("I1");
    leg.me = t.number("me");
    leg.lce = t.number("lce");
    leg.Ie = t.number("Ie");
    leg.delta_e = t.number("delta_e");
    leg.l2 = t.number("l2");
    return LegModel::from_physical(leg);
  } catch (const LegParameterError& error) {
    const std::string key = error.parameter().empty() ? t.path() : t.key(error.parameter());
    throw ScenarioError(key, error.what());
  }
}

SlidingModeParameters read_controller(const TableReader& t, bool& bounds_given) {
  if (t.path() == "slave.controller") {
    t.allow_only({"type", "lambda", "switching", "boundary_layer", "gain", "pbar", "xi", "k", "rate"});
  } else {
    t.allow_only({"type", "lambda", "switching", "boundary_layer", "gain", "pbar", "xi", "k"});
  }
  (void)t.string("type", {"smc"});
  SlidingModeParameters c;
  c.lambda = t.numbers<2>("lambda");
  const std::string switching = t.string("switching", {"sign", "saturation", "tanh"});
  c.switching = switching == "sign" ? Switching::sign
                                    : (switching == "saturation" ? Switching::saturation : Switching::tanh);
  if (c.switching != Switching::sign || t.has("boundary_layer"))
    c.boundary_layer = t.number("boundary_layer");
  const std::string gain = t.string("gain", {"regressor", "constant"});
  c.gain = gain == "regressor" ? GainType::regressor : GainType::constant;
  if (c.gain == GainType::constant) c.k = t.numbers<2>("k");
  bounds_given = c.gain == GainType::regressor || t.has("pbar") || t.has("xi");
  if (bounds_given) {
    c.pbar = t.numbers<4>("pbar");
    c.xi = t.number("xi");
  }
  return c;
}

/// `driven`: a master that plays its trajectory back, with no controller and no initial
/// state of its own (both optional; given, they are read and checked but not used).
LegSetup read_leg_setup(const TableReader& t, bool driven = false) {
  if (t.path() == "master") {
    t.allow_only({"mode", "leg", "controller", "initial", "sensors", "differentiator"});
  } else {
    t.allow_only({"leg", "controller", "initial", "sensors", "differentiator", "actuator", "watchdog"});
  }
  LegModel leg = read_leg(t.table("leg"));
  bool bounds_given = false;
  SlidingModeParameters controller;
  if (!driven || t.has("controller")) controller = read_controller(t.table("controller"), bounds_given);
  LegSetup setup{leg, controller, bounds_given, Vector2::Zero(), Vector2::Zero()};
  if (!driven || t.has("initial")) {
    const TableReader initial = t.table("initial");
    initial.allow_only({"q", "dq"});
    setup.initial_q = initial.numbers<2>("q");
    setup.initial_dq = initial.numbers<2>("dq");
  }
  return setup;
}

JointColumn joint_column(std::string name, double sign, double offset) {
  JointColumn column;
  column.name = std::move(name);
  column.sign = sign;
  column.offset = offset;
  return column;
}

/// [trajectory] with type = "recorded" (docs/scenario-extensions.md).
RecordedPath read_recorded_path(const TableReader& t, const std::filesystem::path& base_directory) {
  t.allow_only({"type", "file", "columns", "sign", "offset", "start", "cutoff", "angles", "compare"});
  RecordedPath recorded;
  const std::string file = t.optional_string("file", "");
  if (!t.has("file") || file.empty()) {
    (void)t.require("file", "the path of a recording (.csv, .mot or .sto), relative to the scenario file");
    throw ScenarioError(t.key("file"), "expected the path of a recording, got an empty string");
  }
  recorded.file =
      std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : base_directory / file;
  const std::array<std::string, 2> columns = t.strings<2>("columns");
  const Vector2 sign = t.has("sign") ? t.numbers<2>("sign") : Vector2(1.0, 1.0);
  const Vector2 offset = t.has("offset") ? t.numbers<2>("offset") : Vector2(-std::numbers::pi / 2.0, 0.0);
  for (std::size_t j = 0; j < 2; ++j) {
    const int i = static_cast<int>(j);
    range(sign[i] == 1.0 || sign[i] == -1.0, t, "sign[" + std::to_string(j) + "]", "1 or -1", sign[i]);
    recorded.motion.joints[j] = joint_column(columns[j], sign[i], offset[i]);
  }
  recorded.motion.start_time = t.optional_number("start").value_or(0.0);
  recorded.motion.cutoff_hz = t.optional_number("cutoff").value_or(8.0);
  range(recorded.motion.cutoff_hz >= 0.0, t, "cutoff", "a cut-off >= 0 Hz (0: no filter)",
        recorded.motion.cutoff_hz);
  if (t.has("angles")) recorded.motion.in_degrees = t.string("angles", {"radians", "degrees"}) == "degrees";
  if (t.has("compare")) {
    const std::array<std::string, 2> other = t.strings<2>("compare");
    recorded.other_leg = std::array<JointColumn, 2>{joint_column(other[0], sign[0], offset[0]),
                                                    joint_column(other[1], sign[1], offset[1])};
  }
  try {
    recorded.recording = std::make_shared<const Recording>(read_recording(recorded.file));
    for (const JointColumn& column : recorded.motion.joints)
      (void)recorded.recording->column_index(column.name);
    if (recorded.other_leg) {
      for (const JointColumn& column : *recorded.other_leg)
        (void)recorded.recording->column_index(column.name);
    }
  } catch (const RecordingError& error) {
    throw ScenarioError(t.key("file"), error.what());
  }
  return recorded;
}

std::array<std::int64_t, 2> counts(const TableReader& t, std::string_view name) {
  const Vector2 values = t.numbers<2>(name);
  std::array<std::int64_t, 2> out{};
  for (int j = 0; j < 2; ++j) {
    range(values[j] >= 0.0 && values[j] <= 9.0e15 && values[j] == std::floor(values[j]), t,
          std::string(name) + "[" + std::to_string(j) + "]", "a whole number >= 0 (0: no quantization)",
          values[j]);
    out[static_cast<std::size_t>(j)] = static_cast<std::int64_t>(values[j]);
  }
  return out;
}

/// [<leg>.sensors] (docs/sensing.md); sample_rate defaults to the controller's rate.
SensorParameters read_sensors(const TableReader& t, double controller_rate) {
  t.allow_only({"sample_rate", "noise_std", "counts_per_turn", "latency", "dropout_probability", "seed"});
  SensorParameters p;
  p.sample_rate = t.optional_number("sample_rate").value_or(controller_rate);
  if (t.has("noise_std")) p.noise_std = t.numbers<2>("noise_std");
  if (t.has("counts_per_turn")) p.counts_per_turn = counts(t, "counts_per_turn");
  p.latency = t.optional_number("latency").value_or(0.0);
  if (t.has("dropout_probability")) p.dropout_probability = t.numbers<2>("dropout_probability");
  if (t.has("seed")) {
    const double seed = t.number("seed");
    range(seed >= 0.0 && seed <= 9.0e15 && seed == std::floor(seed), t, "seed", "a whole number >= 0", seed);
    p.seed = static_cast<std::uint64_t>(seed);
  }
  return p;
}

LevantParameters read_differentiator(const TableReader& t) {
  t.allow_only({"lipschitz", "lambda"});
  LevantParameters p;
  if (t.has("lipschitz")) p.lipschitz = t.numbers<2>("lipschitz");
  if (t.has("lambda")) {
    const Eigen::Vector3d lambda = t.numbers<3>("lambda");
    p.lambda = {lambda[0], lambda[1], lambda[2]};
  }
  return p;
}

ActuatorParameters read_actuator(const TableReader& t) {
  t.allow_only({"max_torque", "max_torque_rate"});
  ActuatorParameters p;
  if (t.has("max_torque")) p.max_torque = t.numbers<2>("max_torque");
  if (t.has("max_torque_rate")) p.max_torque_rate = t.numbers<2>("max_torque_rate");
  return p;
}

WatchdogParameters read_watchdog(const TableReader& t) {
  t.allow_only({"stale_timeout", "recover_time", "q_min", "q_max", "max_velocity", "damping"});
  WatchdogParameters p;
  p.stale_timeout = t.optional_number("stale_timeout").value_or(p.stale_timeout);
  p.recover_time = t.optional_number("recover_time").value_or(p.recover_time);
  if (t.has("q_min")) p.q_min = t.numbers<2>("q_min");
  if (t.has("q_max")) p.q_max = t.numbers<2>("q_max");
  if (t.has("max_velocity")) p.max_velocity = t.numbers<2>("max_velocity");
  if (t.has("damping")) p.damping = t.numbers<2>("damping");
  return p;
}

/// The sampled controller's tables; each needs slave.controller.rate.
std::optional<SampledControlSettings> read_sampled(const TableReader& root) {
  const TableReader master = root.table("master");
  const TableReader slave = root.table("slave");
  const std::optional<double> rate = slave.table("controller", false).optional_number("rate");
  if (!rate) {
    for (const auto& [leg, name] : {std::pair{&master, "sensors"}, std::pair{&master, "differentiator"},
                                    std::pair{&slave, "sensors"}, std::pair{&slave, "differentiator"},
                                    std::pair{&slave, "actuator"}, std::pair{&slave, "watchdog"}}) {
      if (leg->has(name)) {
        throw ScenarioError(leg->key(name), "needs a sampled controller: give slave.controller.rate (Hz)");
      }
    }
    return std::nullopt;
  }
  SampledControlSettings sampled;
  sampled.rate = *rate;
  if (master.has("sensors")) sampled.master_sensors = read_sensors(master.table("sensors"), *rate);
  if (slave.has("sensors")) sampled.slave_sensors = read_sensors(slave.table("sensors"), *rate);
  if (master.has("differentiator"))
    sampled.master_differentiator = read_differentiator(master.table("differentiator"));
  if (slave.has("differentiator"))
    sampled.slave_differentiator = read_differentiator(slave.table("differentiator"));
  if (slave.has("actuator")) sampled.actuator = read_actuator(slave.table("actuator"));
  if (slave.has("watchdog")) sampled.watchdog = read_watchdog(slave.table("watchdog"));
  return sampled;
}

CirclePath read_circle_path(const TableReader& path_table) {
  path_table.allow_only({"type", "center", "radius", "omega", "phase", "knee"});
  CirclePath path;
  path.center = path_table.numbers<2>("center");
  path.radius = path_table.number("radius");
  path.omega = path_table.number("omega");
  path.phase = path_table.number("phase");
  const double knee = path_table.number("knee");
  range(knee == 1.0 || knee == -1.0, path_table, "knee", "1 or -1", knee);
  path.knee = static_cast<int>(knee);
  return path;
}

}  // namespace

toml::table parse_scenario_document(std::string_view text, std::string_view source) {
  try {
    return parse_toml_text(text, source);
  } catch (const TomlSyntaxError& error) {
    throw ScenarioError("", error.what());
  }
}

Scenario parse_scenario(std::string_view text, std::string_view source,
                        const std::filesystem::path& base_directory) {
  return scenario_from_document(parse_scenario_document(text, source), base_directory);
}

Scenario scenario_from_document(const toml::table& document, const std::filesystem::path& base_directory) {
  const TableReader root(document, "");
  root.allow_only({"name", "simulation", "trajectory", "sync", "master", "slave", "metrics"});

  const TableReader sim_table = root.table("simulation");
  sim_table.allow_only({"duration", "integrator", "rtol", "atol", "max_step", "step", "output_dt"});
  SimulationSettings sim;
  sim.duration = sim_table.number("duration");
  const std::string integrator =
      sim_table.string("integrator", {"dopri5", "rk4", "rosenbrock23", "rodas4", "rodas3"});
  sim.integrator = *integrator_from_string(integrator);
  sim.rtol = sim_table.optional_number("rtol");
  sim.atol = sim_table.optional_number("atol");
  sim.max_step = sim_table.optional_number("max_step");
  sim.step = sim_table.optional_number("step");
  sim.output_dt = sim_table.number("output_dt");

  TrajectorySettings trajectory;
  const TableReader path_table = root.table("trajectory");
  if (path_table.string("type", {"circle", "recorded"}) == "circle") {
    trajectory = read_circle_path(path_table);
  } else {
    trajectory = read_recorded_path(path_table, base_directory);
  }

  const TableReader sync_table = root.table("sync");
  sync_table.allow_only({"mode", "period", "estimator", "initial_period", "min_period", "max_period"});
  SyncSettings sync;
  sync.mode =
      sync_table.string("mode", {"phase", "anti-phase"}) == "phase" ? SyncMode::phase : SyncMode::anti_phase;
  sync.period = sync_table.optional_number("period");
  if (sync_table.has("estimator")) {
    (void)sync_table.string("estimator", {"zero-crossing"});
    sync.estimate_period = true;
  } else {
    for (const char* name : {"initial_period", "min_period", "max_period"}) {
      if (sync_table.has(name))
        throw ScenarioError(sync_table.key(name), "needs sync.estimator = \"zero-crossing\"");
    }
  }
  sync.estimator.initial_period = sync_table.optional_number("initial_period").value_or(1.0);
  sync.estimator.min_period = sync_table.optional_number("min_period").value_or(0.3);
  sync.estimator.max_period = sync_table.optional_number("max_period").value_or(3.0);

  const TableReader master_table = root.table("master");
  MasterMode master_mode = MasterMode::controlled;
  if (master_table.has("mode")) {
    master_mode = master_table.string("mode", {"controlled", "driven"}) == "driven" ? MasterMode::driven
                                                                                    : MasterMode::controlled;
  }
  LegSetup master = read_leg_setup(master_table, master_mode == MasterMode::driven);
  LegSetup slave = read_leg_setup(root.table("slave"));

  const TableReader metrics = root.table("metrics", false);
  metrics.allow_only({"sync_tolerance"});

  Scenario scenario{root.optional_string("name", "scenario"),
                    sim,
                    std::move(trajectory),
                    master_mode,
                    sync,
                    std::move(master),
                    std::move(slave),
                    metrics.optional_number("sync_tolerance").value_or(0.01),
                    std::nullopt};
  scenario.sampled = read_sampled(root);
  (void)validate(scenario);
  return scenario;
}

Scenario read_scenario_file(const std::filesystem::path& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw ScenarioError("", "cannot read the scenario file " + path.string() + ": it is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError("", "cannot read the scenario file " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError("", "cannot read the scenario file " + path.string());
  return parse_scenario(text.str(), path.string(), path.parent_path());
}

}  // namespace legsync
