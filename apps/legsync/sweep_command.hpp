// `legsync sweep SPEC --out DIR`: the cases of a sweep spec (docs/sweeps.md), each a full run,
// on every core (and every MPI rank under mpirun), resumable, into sweep.csv and a figure. The
// work is the library's (legsync/sweep/run_sweep.hpp); this is its command line.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "legsync/io/timeseries_files.hpp"

namespace legsync::cli {

struct SweepCommandOptions {
  std::string spec;               ///< the sweep spec file (TOML)
  std::string out = "out/sweep";  ///< the sweep folder
  int threads = 0;                ///< worker threads per process; 0: every core it may use
  bool keep_cases = false;        ///< also each case's time series and summary.json
  TimeseriesFormat case_timeseries = TimeseriesFormat::csv;  ///< the kept cases' time series files
  bool restart = false;                                      ///< discard the folder's results first
  bool figures = true;                                       ///< the heat map or histogram
  bool quiet = false;
};

/// Adds the `sweep` subcommand and its options to `app`, filling `options`.
CLI::App* add_sweep_subcommand(CLI::App& app, SweepCommandOptions& options);

/// Runs the sweep (joining MPI when an MPI launcher started the process), prints its summary
/// and returns the exit code: 0 done (whatever its cases' statuses), 2 a bad spec or a folder
/// holding another spec's results, 1 a file that could not be written.
int sweep_command(const SweepCommandOptions& options, int& argc, char**& argv);

}  // namespace legsync::cli
