// legsync: simulate, check and plot master-slave synchronization of planar two-link legs.
#include <CLI/CLI.hpp>
#include <iostream>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "bench_command.hpp"
#include "cli_support.hpp"
#include "commands.hpp"
#include "legsync/io/summary_json.hpp"
#include "loop_command.hpp"
#include "sweep_command.hpp"

int main(int argc, char** argv) {
  using namespace legsync::cli;
#if defined(__GLIBC__)
  // Keep the memory the process has grown: no block of its own mapping below 64 MiB, no
  // trimming of the heaps below 256 MiB free. A sweep's cases and the bench's repetitions
  // allocate the same buffers again and again, and glibc's defaults return them to the system
  // between cases, so that the next case pays a page fault per 4 KiB again (about 12 us on a
  // virtual machine; docs/performance.md, "A run's setup and its first touch of memory").
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  CLI::App app{
      "legsync: a prosthetic leg (slave) synchronized with a natural leg (master), both planar "
      "two-link legs under sliding-mode control (Ramirez-Ramirez et al.). `legsync run` reproduces "
      "the paper's section 6; `legsync COMMAND --help` documents each command."};
  app.set_version_flag("--version", std::string("legsync ") + legsync::version());
  app.require_subcommand(1);

  RunOptions run;
  CLI::App* run_app = app.add_subcommand(
      "run", "Simulate a scenario and write timeseries.csv, summary.json and the paper's figures 3-5");
  run_app->add_option("scenario", run.scenario,
                      "Scenario file (TOML, docs/scenario.md); default: the "
                      "embedded paper scenario (`legsync scenario paper`)");
  run_app->add_option("-o,--out", run.out, "Output folder, created if missing")->capture_default_str();
  run_app->add_flag(
      "--no-figures", [&](std::int64_t) { run.figures = false; }, "Skip the PNG figures (no gnuplot needed)");
  run_app->add_flag("-q,--quiet", run.quiet, "Print nothing but errors");
  run_app->add_option("--integrator", run.integrator, "Override simulation.integrator")
      ->check(CLI::IsMember({"dopri5", "rk4", "rosenbrock23", "rodas4", "rodas3"}));
  run_app->add_option("--rtol", run.rtol, "Override simulation.rtol (adaptive integrators)");
  run_app->add_option("--atol", run.atol, "Override simulation.atol (adaptive integrators)");
  run_app->add_option("--max-step", run.max_step, "Override simulation.max_step, s (adaptive integrators)");
  run_app->add_option("--step", run.step, "Override simulation.step, s (rk4)");
  add_timeseries_option(*run_app, run.timeseries,
                        "Which time series to write: csv (timeseries.csv, the contract's file; the default), "
                        "npy (timeseries.npy, the same rows as a NumPy record array: "
                        "numpy.load(file)[\"qs1\"]; written in about a twentieth of the CSV's time) or both");

  CheckOptions check;
  CLI::App* check_app = app.add_subcommand(
      "check",
      "Validate a scenario without running it; print both legs' base parameters, the eq. 28 "
      "gains and whether each pbar bounds its leg's |p|");
  check_app->add_option("scenario", check.scenario, "Scenario file; default: the embedded paper scenario");
  check_app->add_flag("--along-run", check.along_run,
                      "Also simulate (no files written) and give the eq. 28 gains with |Y| bounded "
                      "along the closed-loop run, transient included");

  std::string which;
  CLI::App* scenario_app =
      app.add_subcommand("scenario", "Print an embedded scenario, ready to copy and edit");
  scenario_app->add_option("name", which, "Which scenario: paper")
      ->required()
      ->check(CLI::IsMember({"paper"}));

  SensitivityOptions sensitivity;
  CLI::App* sensitivity_app = app.add_subcommand(
      "sensitivity",
      "Run a sampled scenario again with more sensor noise and more sensor latency (a built-in set of "
      "12 runs on all cores) and write sensitivity.csv and sensitivity.png: how the synchronization error "
      "grows");
  sensitivity_app->add_option("scenario", sensitivity.scenario, "Scenario file with slave.controller.rate")
      ->required();
  sensitivity_app->add_option("-o,--out", sensitivity.out, "Output folder, created if missing")
      ->capture_default_str();
  sensitivity_app->add_option("--threads", sensitivity.threads, "Threads (0: all cores)")
      ->capture_default_str();
  sensitivity_app->add_flag(
      "--no-figures", [&](std::int64_t) { sensitivity.figures = false; }, "Skip sensitivity.png");

  BenchOptions bench;
  CLI::App* bench_app = add_bench_subcommand(app, bench);

  LoopOptions loop;
  CLI::App* loop_app = add_loop_subcommand(app, loop);

  SweepCommandOptions sweep;
  CLI::App* sweep_app = add_sweep_subcommand(app, sweep);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  if (run_app->parsed()) return run_command(run);
  if (check_app->parsed()) return check_command(check);
  if (scenario_app->parsed()) return scenario_command(which);
  if (sensitivity_app->parsed()) return sensitivity_command(sensitivity);
  if (bench_app->parsed()) return bench_command(bench, argc, argv);
  if (loop_app->parsed()) return loop_command(loop);
  if (sweep_app->parsed()) return sweep_command(sweep, argc, argv);
  return kExitBadInput;
}
