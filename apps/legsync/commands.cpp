#include "commands.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <sstream>

#include "cli_support.hpp"
#include "legsync/control/gain_design.hpp"
#include "legsync/io/atomic_file.hpp"
#include "legsync/io/gait_csv.hpp"
#include "legsync/io/scenario_reader.hpp"
#include "legsync/io/summary_json.hpp"
#include "legsync/io/timeseries_files.hpp"
#include "legsync/metrics/gait_metrics.hpp"
#include "legsync/metrics/sync_metrics.hpp"
#include "legsync/plot/figures.hpp"
#include "legsync/sim/integration_error.hpp"
#include "legsync/sim/sensitivity.hpp"
#include "legsync/sim/simulate.hpp"
#include "legsync/sim/stiffness.hpp"

namespace legsync::cli {
namespace {

namespace fs = std::filesystem;

/// The files a run writes; removed before a new run so a failed one leaves none behind
/// that could pass for its results.
constexpr const char* kResultFiles[] = {"timeseries.csv",   "timeseries.npy",     "summary.json",
                                        "figure3_legs.png", "figure4_joints.png", "figure5_torques.png",
                                        "gait.csv",         "events.csv",         "gait_joints.png",
                                        "gait_cycle.png",   "gait_sync.png"};

Scenario load(const std::string& file) { return file.empty() ? paper_scenario() : read_scenario_file(file); }

/// Progress on long runs: a live line on a terminal, a line per 10 % otherwise; silent for
/// the first second so short runs print nothing.
class Progress {
 public:
  Progress(double duration, bool enabled)
      : duration_(duration),
        enabled_(enabled),
        terminal_(::isatty(STDERR_FILENO) != 0),
        start_(std::chrono::steady_clock::now()) {}
  void operator()(double t) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (elapsed < 1.0) return;
    const double fraction = t / duration_;
    if (terminal_) {
      if (now - last_ < std::chrono::milliseconds(200)) return;
      last_ = now;
      const double eta = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
      std::fprintf(stderr, "\r  simulating: t = %.3f of %.3f s (%3.0f %%), %.0f s left   ", t, duration_,
                   100.0 * fraction, eta);
      shown_ = true;
    } else if (fraction >= next_report_) {
      std::fprintf(stderr, "  simulating: t = %.3f of %.3f s (%.0f %%)\n", t, duration_, 100.0 * fraction);
      next_report_ += 0.1;
    }
  }
  void finish() {
    if (shown_) std::fprintf(stderr, "\r%80s\r", "");
  }

 private:
  double duration_;
  bool enabled_, terminal_;
  bool shown_ = false;
  double next_report_ = 0.1;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace

int run_command(const RunOptions& options) {
  std::optional<Scenario> loaded;
  try {
    loaded = load(options.scenario);
    if (options.integrator) loaded->simulation.integrator = *integrator_from_string(*options.integrator);
    if (options.rtol) loaded->simulation.rtol = options.rtol;
    if (options.atol) loaded->simulation.atol = options.atol;
    if (options.max_step) loaded->simulation.max_step = options.max_step;
    if (options.step) loaded->simulation.step = options.step;
    (void)validate_settings(*loaded);  // the overrides, named by their keys
  } catch (const std::invalid_argument& error) {
    std::cerr << "legsync run: bad input: " << error.what() << "\n";
    return kExitBadInput;
  }
  const Scenario& scenario = *loaded;

  const fs::path out = options.out;
  try {
    if (options.figures && !gnuplot_available()) {
      std::cerr << "legsync run: gnuplot with PNG output is needed for the figures: install it "
                   "(apt-get install gnuplot-nox) or run with --no-figures\n";
      return kExitRunFailed;
    }
    prepare_output_folder(out, kResultFiles);
    Progress progress(scenario.simulation.duration, !options.quiet);
    SimulationOptions sim_options;
    sim_options.progress = [&](double t) { progress(t); };
    SimulationResult result;
    try {
      result = simulate(scenario, sim_options);
    } catch (...) {
      progress.finish();
      throw;
    }
    progress.finish();
    if (!options.quiet) print_warnings(result.warnings);
    const RunMetrics metrics = compute_metrics(result.rows, scenario.sync_tolerance);

    // summary.json last: its presence says the run is complete.
    write_timeseries_files(out, result.rows, options.timeseries);
    if (!result.gait.empty()) write_gait_csv(out / "gait.csv", result);
    if (scenario.sampled) write_events_csv(out / "events.csv", result);
    std::vector<fs::path> figures;
    if (options.figures) figures = write_figures(scenario, result, out);
    write_summary_json(out / "summary.json", scenario, result, metrics);

    if (!options.quiet) {
      std::cout << std::setprecision(4);
      std::cout << "legsync run: " << scenario.name << " (" << to_string(scenario.sync.mode) << ", "
                << scenario.simulation.duration << " s, " << to_string(scenario.simulation.integrator)
                << ")\n";
      print_metrics(std::cout, scenario, metrics);
      if (const std::optional<OtherLegMetrics> other = other_leg_metrics(scenario, result)) {
        constexpr double kDegrees = 180.0 / std::numbers::pi;
        std::cout << std::setprecision(3) << "  other leg (from " << other->scored_from
                  << " s): RMS slave - other leg " << format_vector(other->rms_slave * kDegrees, 3)
                  << " deg, reference - other leg " << format_vector(other->rms_reference * kDegrees, 3)
                  << " deg\n"
                  << std::setprecision(4);
      }
      std::cout << "  " << result.statistics.accepted_steps << " steps (" << result.statistics.rejected_steps
                << " rejected), " << result.statistics.rhs_evaluations << " rhs evaluations, ";
      if (result.statistics.jacobian_evaluations > 0) {
        std::cout << result.statistics.jacobian_evaluations << " jacobians, ";
      }
      std::cout << std::setprecision(3) << result.wall_time_s << " s wall time\n";
      std::cout << "  wrote ";
      for (const std::string_view file : timeseries_files(options.timeseries)) {
        std::cout << (out / file).string() << ", ";
      }
      std::cout << (out / "summary.json").string();
      if (!result.gait.empty()) std::cout << ", gait.csv";
      if (scenario.sampled) std::cout << ", events.csv (" << result.events.size() << " events)";
      for (const fs::path& f : figures) std::cout << ", " << f.filename().string();
      std::cout << "\n";
    }
    return kExitSuccess;
  } catch (const std::invalid_argument& error) {
    std::cerr << "legsync run: bad input: " << error.what() << "\n";
    return kExitBadInput;
  } catch (const IntegrationError& error) {
    std::cerr << "legsync run: the run failed: " << error.what() << "\nno results were written to "
              << out.string() << "\n";
  } catch (const OutputError& error) {
    // An unwritable folder, a full disk, a number that is not finite: no result is left.
    std::cerr << "legsync run: cannot write the results: " << error.what() << "\nno results were left in "
              << out.string() << "\n";
  } catch (const std::exception& error) {
    std::cerr << "legsync run: the run failed: " << error.what() << "\n";
  }
  // Leave nothing that looks complete.
  remove_files(out, kResultFiles);
  return kExitRunFailed;
}

int check_command(const CheckOptions& options) {
  std::optional<Scenario> loaded;
  std::optional<MasterTrajectory> checked_path;
  std::vector<std::string> warnings;
  try {
    loaded = load(options.scenario);
    warnings = validate_settings(*loaded);
    checked_path = make_trajectory(*loaded);
  } catch (const std::invalid_argument& error) {
    std::cerr << "legsync check: bad input: " << error.what() << "\n";
    return kExitBadInput;
  }
  const Scenario& scenario = *loaded;
  const MasterTrajectory& trajectory = *checked_path;
  std::cout << std::setprecision(6);
  std::cout << "scenario " << scenario.name << ": valid (" << to_string(scenario.sync.mode);
  if (scenario.sync.mode == SyncMode::anti_phase) std::cout << ", delay " << scenario.delay() << " s";
  std::cout << ", " << scenario.simulation.duration << " s)\n";
  const DesiredState start = trajectory.evaluate(0.0);
  std::cout << "  desired path starts at foot " << format_vector(start.foot, 6)
            << " m, q_d(0) = " << format_vector(start.joints.q, 6) << " rad\n";

  // The path's joint references, for eq. 28 "along the path".
  std::vector<JointReference> path;
  for (double t : output_times(scenario.simulation.duration, std::min(scenario.simulation.output_dt, 1e-3))) {
    path.push_back(trajectory.evaluate(t).joints);
  }
  std::optional<SimulationResult> run;
  if (options.along_run) {
    try {
      SimulationOptions analysis;
      analysis.stiffness_points = 400;
      run = simulate(scenario, analysis);
    } catch (const std::exception& error) {
      std::cerr << "legsync check: the run failed: " << error.what() << "\n";
      return kExitRunFailed;
    }
  }
  const auto report = [&](const char* name, const LegSetup& setup, const RegressorBound* run_bound) {
    const BaseLegParameters& b = setup.leg.base();
    std::cout << "\n" << name << " leg\n";
    if (setup.leg.physical()) {
      const PhysicalLegParameters& p = *setup.leg.physical();
      std::cout << "  physical: m1 " << p.m1 << " kg, l1 " << p.l1 << " m, lc1 " << p.lc1 << " m, I1 " << p.I1
                << " kg m^2, me " << p.me << " kg, lce " << p.lce << " m, Ie " << p.Ie << " kg m^2, delta_e "
                << p.delta_e << " rad, l2 " << p.l2 << " m\n";
    }
    std::cout << "  base: alpha " << b.alpha << ", beta " << b.beta << ", epsilon " << b.epsilon << ", eta "
              << b.eta << " (kg m^2), rho1 " << b.rho1 << " kg m^2, rho2 " << b.rho2 << " 1/s^2\n";
    if (&setup == &scenario.master && scenario.master_mode == MasterMode::driven) {
      std::cout << "  driven: the trajectory played back exactly (no controller); its torque is the inverse "
                   "dynamics along it\n";
      return;
    }
    const SlidingModeParameters& c = setup.controller;
    std::cout << "  controller: smc, lambda " << format_vector(c.lambda) << " 1/s, "
              << to_string(c.switching);
    if (c.switching != Switching::sign) std::cout << " (boundary layer " << c.boundary_layer << " rad/s)";
    std::cout << ", " << to_string(c.gain) << " gain";
    if (c.gain == GainType::constant) std::cout << " k = " << format_vector(c.k) << " N m";
    if (&setup == &scenario.slave && scenario.sampled)
      std::cout << ", sampled at " << scenario.sampled->rate << " Hz";
    std::cout << "\n";
    const GainDesign along_path = design_gains(setup, regressor_bound_along(setup.leg, path));
    std::cout << "  eq. 28 bounds: pbar " << format_vector(along_path.pbar) << " kg m^2, xi " << along_path.xi
              << " N m" << (along_path.bounds_given ? "" : "  (not in the scenario: default |p| + 0.5, 0.1)")
              << "\n";
    const auto unbounded = unbounded_parameters(setup.leg, along_path.pbar);
    if (unbounded.empty()) {
      std::cout << "  pbar bounds |p| = " << format_vector(setup.leg.p().cwiseAbs()) << ": yes\n";
    } else {
      for (const auto& u : unbounded) {
        std::cout << "  pbar does NOT bound |" << u.name << "| = " << u.magnitude << " (pbar = " << u.bound
                  << "): eq. 28 does not guarantee sliding (MODEL.md erratum 6)\n";
      }
    }
    std::cout << "  eq. 28 gains, |Y| bounded along the desired path: k = " << format_vector(along_path.k, 6)
              << " N m\n";
    if (run_bound != nullptr) {
      std::cout << "  eq. 28 gains, |Y| bounded along the closed-loop run: k = "
                << format_vector(design_gains(setup, *run_bound).k, 6) << " N m\n";
    }
  };
  report("master", scenario.master, run ? &run->master_regressor_bound : nullptr);
  report("slave", scenario.slave, run ? &run->slave_regressor_bound : nullptr);

  const auto stiffness = [&](const StiffnessReport& r) {
    std::cout << std::setprecision(4) << "  " << r.where << " (" << r.points << " states):\n"
              << "    fastest eigenvalue " << r.fastest_eigenvalue.real();
    if (r.fastest_eigenvalue.imag() != 0.0)
      std::cout << " " << (r.fastest_eigenvalue.imag() > 0 ? "+" : "-") << " "
                << std::abs(r.fastest_eigenvalue.imag()) << "i";
    std::cout << " 1/s (at t = " << r.time_of_fastest << " s)\n"
              << "    largest stable step: rk4 " << r.rk4_max_step * 1e3 << " ms, explicit Euler "
              << r.euler_max_step * 1e3 << " ms\n"
              << "    largest stable period of a sampled (zero-order hold) controller: "
              << r.sampled_controller_max_period * 1e3 << " ms (" << 1.0 / r.sampled_controller_max_period
              << " Hz)\n";
  };
  std::cout << "\nstiffness of the closed loop\n";
  const StiffnessReport along_path = stiffness_along_path(scenario);
  stiffness(along_path);
  if (run && run->stiffness) stiffness(*run->stiffness);
  for (const std::string& w : stability_warnings(scenario, along_path)) warnings.push_back(w);
  if (!warnings.empty()) std::cout << "\n";
  print_warnings(warnings);
  return kExitSuccess;
}

int sensitivity_command(const SensitivityOptions& options) {
  constexpr const char* kFiles[] = {"sensitivity.csv", "sensitivity.png"};
  std::optional<Scenario> loaded;
  try {
    loaded = read_scenario_file(options.scenario);
    if (!loaded->sampled) {
      throw ScenarioError("slave.controller.rate",
                          "the sensitivity study needs a sampled controller: give it");
    }
    (void)validate(*loaded);
  } catch (const std::invalid_argument& error) {
    std::cerr << "legsync sensitivity: bad input: " << error.what() << "\n";
    return kExitBadInput;
  }
  const fs::path out = options.out;
  try {
    if (options.figures && !gnuplot_available()) {
      std::cerr << "legsync sensitivity: gnuplot is needed for the figure: install gnuplot-nox or run with "
                   "--no-figures\n";
      return kExitRunFailed;
    }
    prepare_output_folder(out, kFiles);
    std::cerr << "legsync sensitivity: " << kSensitivityNoise.size() + kSensitivityLatency.size()
              << " runs of " << loaded->name << "...\n";
    const std::vector<SensitivityCase> cases = run_sensitivity(*loaded, options.threads);
    std::ostringstream csv;
    csv.precision(17);
    csv << "varied,value,ok,rms_es1,rms_es2,rms_other1,rms_other2,safe_state,failure\n";
    for (const SensitivityCase& c : cases) {
      std::string failure = c.failure;
      for (char& ch : failure) {
        if (ch == ',' || ch == '\n' || ch == '"') ch = ' ';
      }
      csv << c.varied << "," << c.value << "," << (c.ok ? 1 : 0) << ",";
      if (c.ok) {
        csv << c.rms_sync_error[0] << "," << c.rms_sync_error[1] << "," << c.rms_other_leg[0] << ","
            << c.rms_other_leg[1];
      } else {
        csv << ",,,";
      }
      csv << "," << (c.safe_state ? 1 : 0) << "," << failure << "\n";
      std::cout << "  " << c.varied << " " << c.value << ": "
                << (c.ok ? "RMS e_s " + format_vector(c.rms_sync_error * 180.0 / std::numbers::pi, 3) + " deg"
                         : "failed: " + c.failure)
                << (c.safe_state ? " (safe state)" : "") << "\n";
    }
    write_file_atomically(out / "sensitivity.csv", csv.str());
    if (options.figures) (void)write_sensitivity_figure(*loaded, cases, out / "sensitivity.png");
    std::cout << "  wrote " << (out / "sensitivity.csv").string()
              << (options.figures ? ", sensitivity.png" : "") << "\n";
    return kExitSuccess;
  } catch (const std::exception& error) {
    std::cerr << "legsync sensitivity: failed: " << error.what() << "\n";
  }
  remove_files(out, kFiles);
  return kExitRunFailed;
}

int scenario_command(const std::string& which) {
  if (which == "paper") {
    std::cout << paper_scenario_text();
    return kExitSuccess;
  }
  std::cerr << "legsync scenario: unknown scenario \"" << which << "\" (known: paper)\n";
  return kExitBadInput;
}

}  // namespace legsync::cli
