#include "legsync/io/summary_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "json_values.hpp"
#include "legsync/io/atomic_file.hpp"
#include "legsync/metrics/gait_metrics.hpp"

namespace legsync {
namespace {

using internal::json_array;
using internal::json_optional;

nlohmann::json gain_json(const GainDesign& design) {
  return {{"pbar", json_array(design.pbar)},
          {"xi", design.xi},
          {"bounds", design.bounds_given ? "scenario" : "default: pbar = |p| + 0.5, xi = 0.1"},
          {"k", json_array(design.k)}};
}

/// Refuses a non-finite number anywhere in the document, naming its key (nlohmann/json would
/// write it as null, which reads as "never" in sync_time).
void check_finite(const nlohmann::json& value, const std::string& key) {
  if (value.is_number_float() && !std::isfinite(value.get<double>())) {
    std::ostringstream message;
    message << "summary.json: " << key << " is " << value.get<double>()
            << "; a result file never holds a non-finite number";
    throw OutputError(message.str());
  }
  if (value.is_object()) {
    for (const auto& [name, item] : value.items()) check_finite(item, key.empty() ? name : key + "." + name);
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i)
      check_finite(value[i], key + "[" + std::to_string(i) + "]");
  }
}

}  // namespace

const char* version() noexcept { return LEGSYNC_VERSION; }

GainDesign design_gains(const LegSetup& setup, const RegressorBound& bound) {
  GainDesign design;
  design.bounds_given = setup.bounds_given;
  design.pbar = setup.bounds_given ? setup.controller.pbar : default_pbar(setup.leg);
  design.xi = setup.bounds_given ? setup.controller.xi : kDefaultXi;
  design.k = eq28_gains(bound, design.pbar, design.xi);
  return design;
}

std::string format_summary_json(const Scenario& scenario, const SimulationResult& result,
                                const RunMetrics& metrics) {
  const SimulationSettings& sim = scenario.simulation;
  nlohmann::json summary = {
      {"name", scenario.name},
      {"steps", result.statistics.accepted_steps},
      {"rhs_evaluations", result.statistics.rhs_evaluations},
      {"wall_time_s", result.wall_time_s},
      {"rejected_steps", result.statistics.rejected_steps},
      {"jacobian_evaluations", result.statistics.jacobian_evaluations},
      {"rows", result.rows.size()},
      {"sync_mode", std::string(to_string(scenario.sync.mode))},
      {"delay_s", result.delay},
      {"simulation",
       {{"duration", sim.duration},
        {"integrator", std::string(to_string(sim.integrator))},
        {"rtol", json_optional(sim.rtol)},
        {"atol", json_optional(sim.atol)},
        {"max_step", json_optional(sim.max_step)},
        {"step", json_optional(sim.step)},
        {"output_dt", sim.output_dt}}},
      {"eq28_gains_along_run",
       {{"master", gain_json(design_gains(scenario.master, result.master_regressor_bound))},
        {"slave", gain_json(design_gains(scenario.slave, result.slave_regressor_bound))}}},
      {"warnings", result.warnings},
      {"legsync_version", version()},
  };
  internal::add_metrics(summary, metrics, scenario.sync_tolerance);
  summary["master_mode"] = std::string(to_string(scenario.master_mode));
  if (scenario.sampled) {
    summary["controller_rate_hz"] = scenario.sampled->rate;
    nlohmann::json events = nlohmann::json::array();
    for (const RunEvent& event : result.events) {
      events.push_back(
          {{"time", event.time},
           {"kind", event.kind},
           {"joint", event.joint < 0 ? nlohmann::json(nullptr) : nlohmann::json(event.joint + 1)},
           {"value", event.value},
           {"message", event.message}});
    }
    summary["events"] = events;
  }
  if (!result.gait.empty()) {
    const GaitRow& last = result.gait.back();
    summary["period_s"] = {{"final", last.period}, {"trusted", last.period_trusted}};
  }
  if (const std::optional<OtherLegMetrics> other = other_leg_metrics(scenario, result)) {
    summary["other_leg"] = internal::json_other_leg(*other);
  }
  check_finite(summary, "");
  return summary.dump(2) + "\n";
}

void write_summary_json(const std::filesystem::path& path, const Scenario& scenario,
                        const SimulationResult& result, const RunMetrics& metrics) {
  write_file_atomically(path, format_summary_json(scenario, result, metrics));
}

}  // namespace legsync
