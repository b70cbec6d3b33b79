// `legsync bench`: legsync's integrators against Boost.Odeint and SUNDIALS CVODE on the same
// closed loop (bench/integrator_comparison.hpp). Built when the bench core is
// (LEGSYNC_BUILD_BENCH); otherwise the command says so and fails.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace legsync::cli {

struct BenchOptions {
  int repetitions = 21;          ///< timed runs per method and setting; the median is reported
  std::string scenario = "all";  ///< a bench scenario's name, or "all"
  std::string reference_dir;     ///< default: the source tree's tests/data/reference
  bool tight = true;             ///< also every adaptive method at rtol 1e-8, atol 1e-10
};

/// Adds the `bench` subcommand and its options to `app`, filling `options`.
CLI::App* add_bench_subcommand(CLI::App& app, BenchOptions& options);

/// Runs the comparison and prints its tables; `argv` is echoed as the command that made them.
int bench_command(const BenchOptions& options, int argc, const char* const* argv);

}  // namespace legsync::cli
