// `legsync loop`: both legs' controllers (legsync::SlidingModeController) in a soft real-time
// loop at a fixed rate against the simulated plant, stepped in real time between the ticks;
// reports the loop's timing (period jitter, wake-up latency, missed deadlines) and the same
// sync metrics as `legsync run`.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "legsync/io/timeseries_files.hpp"

namespace legsync::cli {

struct LoopOptions {
  std::string scenario;          ///< file; empty: the embedded paper scenario
  double rate = 1000.0;          ///< control rate, Hz
  double duration = 10.0;        ///< s; rate x duration must be a whole number of ticks
  std::string out = "out/loop";  ///< output folder
  bool figures = true;           ///< loop_jitter.png
  bool quiet = false;
  int priority = 80;  ///< SCHED_FIFO priority asked for
  int substeps = 0;   ///< RK4 steps of the plant per control period; 0: each at most 0.1 ms
  TimeseriesFormat timeseries = TimeseriesFormat::csv;  ///< which time series files
};

/// Adds the `loop` subcommand and its options to `app`, filling `options`.
CLI::App* add_loop_subcommand(CLI::App& app, LoopOptions& options);

/// Runs the loop, prints its report and writes loop.csv, timeseries.csv (or .npy), loop_summary.json
/// and loop_jitter.png into options.out. Exit code 0, 2 (bad input) or 1 (failed run).
int loop_command(const LoopOptions& options);

}  // namespace legsync::cli
