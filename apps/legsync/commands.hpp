// The subcommands of the legsync command line. Each returns the process exit code:
// 0 success, 2 bad input, 1 a failed run.
#pragma once

#include <optional>
#include <string>

#include "legsync/io/timeseries_files.hpp"

namespace legsync::cli {

inline constexpr int kExitSuccess = 0;
inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitBadInput = 2;

struct RunOptions {
  std::string scenario;         ///< file; empty: the embedded paper scenario
  std::string out = "out/run";  ///< output folder
  bool figures = true;
  bool quiet = false;
  std::optional<std::string> integrator;                ///< override of simulation.integrator
  std::optional<double> rtol, atol, max_step, step;     ///< overrides of [simulation]
  TimeseriesFormat timeseries = TimeseriesFormat::csv;  ///< which time series files
};
int run_command(const RunOptions& options);

struct CheckOptions {
  std::string scenario;    ///< file; empty: the embedded paper scenario
  bool along_run = false;  ///< also simulate, for the eq. 28 gains along the closed-loop run
};
int check_command(const CheckOptions& options);

int scenario_command(const std::string& which);

struct SensitivityOptions {
  std::string scenario;
  std::string out = "out/sensitivity";
  unsigned threads = 0;
  bool figures = true;
};
/// `legsync sensitivity`: sensitivity.csv and sensitivity.png (legsync/sim/sensitivity.hpp).
int sensitivity_command(const SensitivityOptions& options);

}  // namespace legsync::cli
