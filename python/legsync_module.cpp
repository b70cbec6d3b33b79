// The legsync Python module (docs/python.md): a thin edge over the C++ library, as
// STYLE.md's "Thin edges" asks. legsync.run(scenario) runs a scenario the way `legsync run`
// does and returns its timeseries.csv columns as numpy arrays and its summary.json as a
// dict; nothing is written to disk.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "legsync/io/scenario_reader.hpp"
#include "legsync/io/summary_json.hpp"
#include "legsync/io/timeseries_files.hpp"
#include "legsync/metrics/sync_metrics.hpp"
#include "legsync/sim/integration_error.hpp"
#include "legsync/sim/simulate.hpp"
#include "legsync/sweep/run_sweep.hpp"

namespace py = pybind11;

namespace legsync::python {
namespace {

/// The settings `legsync run` can override from its command line, as keyword arguments.
struct Overrides {
  std::optional<std::string> integrator;
  std::optional<double> rtol, atol, max_step, step;
};

/// A scenario from what run() accepts: a path (os.PathLike), "paper", TOML text (a str
/// with a line break; a recording it names is read from the current directory), or else a
/// str naming a file. A file that is not there is FileNotFoundError; everything about its
/// content is ScenarioError (ValueError).
Scenario load(const py::object& scenario) {
  const py::object os_pathlike = py::module_::import("os").attr("PathLike");
  std::optional<std::filesystem::path> file;
  if (py::isinstance(scenario, os_pathlike)) {
    file = py::module_::import("os").attr("fspath")(scenario).cast<std::string>();
  } else if (py::isinstance<py::str>(scenario)) {
    const std::string text = scenario.cast<std::string>();
    if (text == "paper") return paper_scenario();
    if (text.find('\n') != std::string::npos) return parse_scenario(text, "<scenario text>");
    file = text;
  } else {
    throw py::type_error(
        "legsync.run: scenario must be a path (str or os.PathLike), TOML text or \"paper\", got " +
        py::str(py::type::of(scenario)).cast<std::string>());
  }
  std::error_code error;
  if (!std::filesystem::exists(*file, error)) {
    PyErr_SetString(PyExc_FileNotFoundError, ("no scenario file " + file->string()).c_str());
    throw py::error_already_set();
  }
  return read_scenario_file(*file);
}

void apply(const Overrides& o, Scenario& scenario) {
  if (o.integrator) {
    const std::optional<IntegratorKind> kind = integrator_from_string(*o.integrator);
    if (!kind) {
      throw ScenarioError("simulation.integrator",
                          "got \"" + *o.integrator +
                              "\", expected \"dopri5\" | \"rk4\" | \"rosenbrock23\" | "
                              "\"rodas4\" | \"rodas3\"");
    }
    scenario.simulation.integrator = *kind;
  }
  if (o.rtol) scenario.simulation.rtol = o.rtol;
  if (o.atol) scenario.simulation.atol = o.atol;
  if (o.max_step) scenario.simulation.max_step = o.max_step;
  if (o.step) scenario.simulation.step = o.step;
  (void)validate_settings(scenario);  // the overrides, named by their keys
}

/// Everything of a run that is not a Python object, made with the GIL released.
struct Run {
  SimulationResult result;
  std::string summary_json;
};

py::dict run(const py::object& scenario_argument, const Overrides& overrides) {
  Scenario scenario = load(scenario_argument);
  apply(overrides, scenario);
  Run run;
  {
    // The simulation touches no Python object: other threads run meanwhile.
    py::gil_scoped_release released;
    run.result = simulate(scenario);
    const RunMetrics metrics = compute_metrics(run.result.rows, scenario.sync_tolerance);
    run.summary_json = format_summary_json(scenario, run.result, metrics);
  }
  const OutputRows& rows = run.result.rows;
  const auto n = static_cast<py::ssize_t>(rows.size());
  std::vector<py::array_t<double>> arrays;
  std::vector<double*> data;
  for (std::size_t c = 0; c < kTimeseriesColumns.size(); ++c) {
    arrays.emplace_back(n);
    data.push_back(arrays.back().mutable_data());
  }
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto values = row_values(rows[static_cast<std::size_t>(i)]);
    for (std::size_t c = 0; c < values.size(); ++c) data[c][i] = values[c];
  }
  py::dict columns;
  for (std::size_t c = 0; c < kTimeseriesColumns.size(); ++c) {
    columns[py::str(std::string(kTimeseriesColumns[c]))] = arrays[c];
  }
  // gait.csv's columns, for a recorded or estimated gait (empty otherwise).
  py::dict gait;
  const std::vector<GaitRow>& gait_rows = run.result.gait;
  if (!gait_rows.empty() && gait_rows.size() == rows.size()) {
    const auto column = [&](const char* name, auto value) {
      py::array_t<double> array(n);
      double* out = array.mutable_data();
      for (std::size_t i = 0; i < gait_rows.size(); ++i) out[i] = value(i);
      gait[name] = array;
    };
    column("t", [&](std::size_t i) { return rows[i].t; });
    if (run.result.has_other_leg) {
      column("qo1", [&](std::size_t i) { return gait_rows[i].other_leg_q[0]; });
      column("qo2", [&](std::size_t i) { return gait_rows[i].other_leg_q[1]; });
      column("eo1", [&](std::size_t i) { return gait_rows[i].other_leg_q[0] - rows[i].qs[0]; });
      column("eo2", [&](std::size_t i) { return gait_rows[i].other_leg_q[1] - rows[i].qs[1]; });
    }
    column("period", [&](std::size_t i) { return gait_rows[i].period; });
    column("cycle_phase", [&](std::size_t i) { return gait_rows[i].cycle_phase; });
    column("period_trusted", [&](std::size_t i) { return gait_rows[i].period_trusted ? 1.0 : 0.0; });
    column("safe_state", [&](std::size_t i) { return gait_rows[i].safe_state ? 1.0 : 0.0; });
  }
  py::dict out;
  out["columns"] = columns;
  out["gait"] = gait;
  // summary.json's text parsed by Python's json: the same keys and values as the file.
  out["summary"] = py::module_::import("json").attr("loads")(run.summary_json);
  out["warnings"] = py::cast(run.result.warnings);
  return out;
}

/// legsync.sweep(): run_sweep() with the GIL released; the table as numpy arrays.
py::dict sweep(const py::object& spec_path, const std::string& out, int threads, bool keep_cases,
               bool restart, const std::string& timeseries) {
  const std::optional<TimeseriesFormat> format = timeseries_format_from_string(timeseries);
  if (!format) {
    throw py::value_error("timeseries: got \"" + timeseries + "\", expected \"csv\", \"npy\" or \"both\"");
  }
  const std::string spec_file = py::module_::import("os").attr("fspath")(spec_path).cast<std::string>();
  const SweepSpec spec = read_sweep_spec(spec_file);
  SweepOptions options;
  options.out = py::module_::import("os").attr("fspath")(py::str(out)).cast<std::string>();
  options.threads = threads;
  options.keep_case_files = keep_cases;
  options.case_timeseries = *format;
  options.restart = restart;
  SweepSummary summary;
  {
    py::gil_scoped_release release;
    summary = run_sweep(spec, options);
  }
  const std::size_t n = summary.results.size();
  py::dict values;
  for (std::size_t p = 0; p < spec.parameters.size(); ++p) {
    py::array_t<double> column(static_cast<py::ssize_t>(n));
    auto view = column.mutable_unchecked<1>();
    for (std::size_t i = 0; i < n; ++i) view(static_cast<py::ssize_t>(i)) = summary.results[i].values[p];
    values[py::str(spec.parameters[p].key)] = column;
  }
  py::list status, messages;
  std::array<py::array_t<double>, 2> sync_time = {py::array_t<double>(static_cast<py::ssize_t>(n)),
                                                  py::array_t<double>(static_cast<py::ssize_t>(n))};
  for (std::size_t i = 0; i < n; ++i) {
    const CaseResult& result = summary.results[i];
    status.append(std::string(to_string(result.status)));
    messages.append(result.message);
    for (int j = 0; j < 2; ++j) {
      // NaN where a joint never synchronized or the case did not run.
      const std::optional<double> time =
          result.metrics ? result.metrics->sync_time[static_cast<std::size_t>(j)] : std::nullopt;
      sync_time[static_cast<std::size_t>(j)].mutable_unchecked<1>()(static_cast<py::ssize_t>(i)) =
          time ? *time : std::numeric_limits<double>::quiet_NaN();
    }
  }
  py::dict out_dict;
  out_dict["values"] = values;
  out_dict["status"] = status;
  out_dict["message"] = messages;
  out_dict["sync_time_1"] = sync_time[0];
  out_dict["sync_time_2"] = sync_time[1];
  out_dict["table"] = summary.table.string();
  out_dict["cases"] = summary.cases;
  out_dict["ok"] = summary.ok;
  out_dict["failed"] = summary.failed;
  out_dict["invalid"] = summary.invalid;
  out_dict["skipped"] = summary.skipped;
  out_dict["complete"] = summary.complete;
  return out_dict;
}

}  // namespace
}  // namespace legsync::python

PYBIND11_MODULE(legsync, m) {
  using namespace legsync;
  m.doc() =
      "legsync: master-slave synchronization of planar two-link legs under sliding-mode control "
      "(docs/python.md).";
  m.attr("__version__") = version();

  // Bad input (a scenario key, named in the message) and a run that fails mid-way (its
  // time and state in the message). Translators are tried latest first: the general
  // std::invalid_argument (bad input without a key) before ScenarioError, its subclass.
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  py::register_exception<ScenarioError>(m, "ScenarioError", PyExc_ValueError);
  py::register_exception<IntegrationError>(m, "RunError", PyExc_RuntimeError);

  m.def(
      "run",
      [](const py::object& scenario, std::optional<std::string> integrator, std::optional<double> rtol,
         std::optional<double> atol, std::optional<double> max_step, std::optional<double> step) {
        return python::run(scenario, {std::move(integrator), rtol, atol, max_step, step});
      },
      py::arg("scenario") = "paper", py::kw_only(), py::arg("integrator") = py::none(),
      py::arg("rtol") = py::none(), py::arg("atol") = py::none(), py::arg("max_step") = py::none(),
      py::arg("step") = py::none(),
      R"doc(Runs a scenario, as `legsync run` does, and returns its results without writing files.

scenario: a path to a TOML scenario file (str or os.PathLike), TOML text (a str with a line
break), or "paper" for the embedded paper scenario. integrator, rtol, atol, max_step (s) and
step (s) override the scenario's [simulation] keys, as the command line's options do.

Returns a dict:
  "columns":  {name: numpy float64 array} for every column of timeseries.csv (t, qd1, ...);
  "summary":  summary.json as a dict (sync_time, tracking_time, rms_es, ...);
  "warnings": the run's warnings (list of str);
  "gait":     gait.csv's columns as numpy arrays, for a recorded or estimated gait ({} otherwise).

Raises legsync.ScenarioError (a ValueError) for bad input, naming the scenario key;
FileNotFoundError for a missing file; legsync.RunError (a RuntimeError) when the run fails
mid-way, naming the time and the state. The GIL is released while the simulation runs.)doc");

  m.def(
      "paper_scenario", [] { return std::string(paper_scenario_text()); },
      "The embedded paper scenario's TOML text (scenarios/paper.toml), ready to edit and pass to run().");

  m.attr("columns") =
      py::cast(std::vector<std::string>(kTimeseriesColumns.begin(), kTimeseriesColumns.end()));

  m.def("sweep", &python::sweep, py::arg("spec"), py::arg("out") = "out/sweep", py::kw_only(),
        py::arg("threads") = 0, py::arg("keep_cases") = false, py::arg("restart") = false,
        py::arg("timeseries") = "csv",
        R"doc(Runs a sweep spec (docs/sweeps.md), as `legsync sweep SPEC --out OUT` does: every case on
`threads` threads (0: all cores), resumable, writing OUT/sweep.csv and the per-case results.
With keep_cases, each ok case keeps summary.json and its time series: timeseries="csv",
"npy" (timeseries.npy, numpy.load-able) or "both", as the command line's --timeseries.

Returns a dict: "values" {scenario key: numpy array of the case values}, "status" (list of
"ok", "failed", "invalid"), "message", "sync_time_1" and "sync_time_2" (numpy arrays, s; NaN
where a joint never synchronized or the case did not run), "table" (the path of sweep.csv),
and the counts "cases", "ok", "failed", "invalid", "skipped" (finished by an earlier run) and
"complete". Raises ValueError for a bad spec, naming its key. The GIL is released meanwhile.)doc");
}
