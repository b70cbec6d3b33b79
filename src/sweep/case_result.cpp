#include "legsync/sweep/case_result.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <new>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "io/json_values.hpp"
#include "legsync/sim/integration_error.hpp"
#include "legsync/sim/simulate.hpp"
#include "sweep/sweep_detail.hpp"
#include "sweep/toml_keys.hpp"

namespace legsync {
namespace {

/// 2: a gait case's "other_leg". A result of format 1 is not read back: its case runs again, so
/// that a resumed gait sweep's table has the other-leg columns of every case.
constexpr const char* kFormat = "legsync sweep case 2";

using internal::add_run_metrics;

[[noreturn]] void bad(const std::string& what) {
  throw std::invalid_argument("not a sweep case result: " + what);
}

const nlohmann::json& field(const nlohmann::json& j, const char* name) {
  const auto it = j.find(name);
  if (it == j.end()) bad(std::string("no \"") + name + "\"");
  return *it;
}

double number_field(const nlohmann::json& j, const char* name) {
  const nlohmann::json& v = field(j, name);
  if (!v.is_number()) bad(std::string("\"") + name + "\" is not a number");
  return v.get<double>();
}

long count_field(const nlohmann::json& j, const char* name) {
  const nlohmann::json& v = field(j, name);
  if (!v.is_number_integer()) bad(std::string("\"") + name + "\" is not a whole number");
  return v.get<long>();
}

Vector2 vector_field(const nlohmann::json& j, const char* name) {
  const nlohmann::json& v = field(j, name);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    bad(std::string("\"") + name + "\" is not two numbers");
  }
  return Vector2(v[0].get<double>(), v[1].get<double>());
}

std::array<std::optional<double>, 2> times_field(const nlohmann::json& j, const char* name) {
  const nlohmann::json& v = field(j, name);
  if (!v.is_array() || v.size() != 2) bad(std::string("\"") + name + "\" is not two times");
  std::array<std::optional<double>, 2> t;
  for (std::size_t i = 0; i < 2; ++i) {
    if (v[i].is_null()) continue;
    if (!v[i].is_number()) bad(std::string("\"") + name + "\" is not two times");
    t[i] = v[i].get<double>();
  }
  return t;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

namespace sweep_detail {

CaseResult unfinished_result(const SweepCase& sweep_case, CaseStatus status, std::string message) {
  CaseResult result;
  result.index = sweep_case.index;
  result.values = sweep_case.values;
  result.status = status;
  result.message = std::move(message);
  return result;
}

CaseRun run_case_keeping(const SweepSpec& spec, const SweepCase& sweep_case, bool keep) {
  const auto start = std::chrono::steady_clock::now();
  CaseRun run;
  CaseResult& result = run.result;
  result.index = sweep_case.index;
  result.values = sweep_case.values;
  std::optional<Scenario> scenario;
  try {
    scenario = case_scenario(spec, sweep_case);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& error) {
    // The reader's refusal (ScenarioError names the key), or a case that does not fit the spec.
    result.status = CaseStatus::invalid;
    result.message = error.what();
    result.wall_time_s = seconds_since(start);
    return run;
  }
  try {
    SimulationResult simulation = simulate(*scenario);
    RunMetrics metrics = compute_metrics(simulation.rows, scenario->sync_tolerance);
    result.status = CaseStatus::ok;
    result.metrics = metrics;
    result.other_leg = other_leg_metrics(*scenario, simulation);
    result.statistics = simulation.statistics;
    result.warnings = simulation.warnings;
    if (keep) {
      scenario->name += " (sweep case " + std::to_string(sweep_case.index) + ")";
      run.scenario = std::move(scenario);
      run.simulation = std::move(simulation);
    }
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const ScenarioError& error) {
    // simulate() validates the scenario and checks the whole path first.
    result = unfinished_result(sweep_case, CaseStatus::invalid, error.what());
  } catch (const std::exception& error) {
    result = unfinished_result(sweep_case, CaseStatus::failed, error.what());
  } catch (...) {
    result = unfinished_result(sweep_case, CaseStatus::failed, "an unknown error");
  }
  result.wall_time_s = seconds_since(start);
  return run;
}

}  // namespace sweep_detail

CaseResult run_case(const SweepSpec& spec, const SweepCase& sweep_case) {
  try {
    return sweep_detail::run_case_keeping(spec, sweep_case, false).result;
  } catch (const std::bad_alloc&) {
    // Out of memory mid-run: a failure of the case, if even that can be recorded.
    return sweep_detail::unfinished_result(sweep_case, CaseStatus::failed, "out of memory");
  }
}

std::optional<double> sync_time_of(const CaseResult& result, SyncTimeMeasure measure) {
  if (result.status != CaseStatus::ok || !result.metrics) return std::nullopt;
  const auto& t = result.metrics->sync_time;
  switch (measure) {
    case SyncTimeMeasure::joint1:
      return t[0];
    case SyncTimeMeasure::joint2:
      return t[1];
    default:
      if (!t[0] || !t[1]) return std::nullopt;
      return std::max(*t[0], *t[1]);
  }
}

std::string format_case_result(const CaseResult& result, std::string_view spec_hash) {
  nlohmann::json j = {
      {"format", kFormat},
      {"spec_hash", std::string(spec_hash)},
      {"index", result.index},
      {"values", result.values},
      {"status", std::string(to_string(result.status))},
      {"message", result.message},
      {"warnings", result.warnings},
      {"wall_time_s", result.wall_time_s},
  };
  if (result.status == CaseStatus::ok && result.metrics) {
    add_run_metrics(j, *result.metrics);
    j["steps"] = result.statistics.accepted_steps;
    j["rejected_steps"] = result.statistics.rejected_steps;
    j["rhs_evaluations"] = result.statistics.rhs_evaluations;
    j["jacobian_evaluations"] = result.statistics.jacobian_evaluations;
    if (result.other_leg) j["other_leg"] = internal::json_other_leg(*result.other_leg);
  }
  // A non-finite number would become null and not read back; a result never holds one.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

CaseResult parse_case_result(std::string_view text, std::string_view spec_hash) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& error) {
    bad(std::string("not valid JSON (") + error.what() + ")");
  }
  if (!j.is_object()) bad("not a JSON object");
  const nlohmann::json& format = field(j, "format");
  if (!format.is_string() || format.get<std::string>() != kFormat) bad("another format");
  const nlohmann::json& hash = field(j, "spec_hash");
  if (!hash.is_string() || hash.get<std::string>() != spec_hash) bad("the result of another spec");

  CaseResult result;
  const nlohmann::json& index = field(j, "index");
  if (!index.is_number_unsigned()) bad("\"index\" is not a case index");
  result.index = index.get<std::size_t>();
  const nlohmann::json& values = field(j, "values");
  if (!values.is_array()) bad("\"values\" is not an array");
  for (const nlohmann::json& v : values) {
    if (!v.is_number()) bad("\"values\" holds a value that is not a number");
    result.values.push_back(v.get<double>());
  }
  const nlohmann::json& status = field(j, "status");
  const std::string status_text = status.is_string() ? status.get<std::string>() : "";
  if (status_text == "ok") {
    result.status = CaseStatus::ok;
  } else if (status_text == "failed") {
    result.status = CaseStatus::failed;
  } else if (status_text == "invalid") {
    result.status = CaseStatus::invalid;
  } else {
    bad("\"status\" is not ok, failed or invalid");
  }
  const nlohmann::json& message = field(j, "message");
  if (!message.is_string()) bad("\"message\" is not a string");
  result.message = message.get<std::string>();
  const nlohmann::json& warnings = field(j, "warnings");
  if (!warnings.is_array()) bad("\"warnings\" is not an array");
  for (const nlohmann::json& w : warnings) {
    if (!w.is_string()) bad("\"warnings\" holds a warning that is not a string");
    result.warnings.push_back(w.get<std::string>());
  }
  result.wall_time_s = number_field(j, "wall_time_s");
  if (result.status == CaseStatus::ok) {
    RunMetrics m;
    m.sync_time = times_field(j, "sync_time");
    m.tracking_time = times_field(j, "tracking_time");
    m.sync_tolerance = vector_field(j, "sync_tolerance_rad");
    m.tracking_tolerance = vector_field(j, "tracking_tolerance_rad");
    m.rms_es = vector_field(j, "rms_es");
    m.rms_em = vector_field(j, "rms_em");
    m.max_abs_tau_m = vector_field(j, "max_abs_tau_m");
    m.max_abs_tau_s = vector_field(j, "max_abs_tau_s");
    result.metrics = m;
    result.statistics.accepted_steps = count_field(j, "steps");
    result.statistics.rejected_steps = count_field(j, "rejected_steps");
    result.statistics.rhs_evaluations = count_field(j, "rhs_evaluations");
    result.statistics.jacobian_evaluations = count_field(j, "jacobian_evaluations");
    if (j.contains("other_leg")) {
      const nlohmann::json& o = field(j, "other_leg");
      if (!o.is_object()) bad("\"other_leg\" is not an object");
      OtherLegMetrics other;
      other.scored_from = number_field(o, "scored_from_s");
      const nlohmann::json& period = field(o, "period_s");
      if (!period.is_null() && !period.is_number()) bad("\"period_s\" is not a number or null");
      if (period.is_number()) other.period = period.get<double>();
      const long rows = count_field(o, "rows");
      if (rows < 0) bad("\"rows\" is negative");
      other.rows = static_cast<std::size_t>(rows);
      other.rms_slave = vector_field(o, "rms_slave_rad");
      other.rms_reference = vector_field(o, "rms_reference_rad");
      result.other_leg = other;
    }
  }
  return result;
}

std::string_view to_string(CaseStatus status) noexcept {
  switch (status) {
    case CaseStatus::ok:
      return "ok";
    case CaseStatus::failed:
      return "failed";
    default:
      return "invalid";
  }
}

}  // namespace legsync
