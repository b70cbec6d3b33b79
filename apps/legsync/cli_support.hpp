// What the subcommands share: formatting for the terminal, the run summary's lines, and
// output folders that never hold a stale result.
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "legsync/io/timeseries_files.hpp"
#include "legsync/metrics/sync_metrics.hpp"
#include "legsync/scenario/scenario.hpp"

namespace legsync::cli {

/// "0.586 s", or "never".
[[nodiscard]] std::string format_time(const std::optional<double>& t);
/// "[a, b, ...]" with `precision` significant digits.
[[nodiscard]] std::string format_vector(const Eigen::VectorXd& v, int precision = 6);
/// "warning: ..." on stderr, one per line.
void print_warnings(const std::vector<std::string>& warnings);
/// The sync, tracking, RMS and peak-torque lines of a run's summary.
void print_metrics(std::ostream& out, const Scenario& scenario, const RunMetrics& metrics);

/// Adds `--timeseries csv|npy|both` to `command`, setting `format`; `description` says what it
/// chooses for that command (the choices are listed by CLI11).
CLI::Option* add_timeseries_option(CLI::App& command, TimeseriesFormat& format,
                                   const std::string& description);

/// Creates `folder` (OutputError when it cannot be, or cannot be written), then removes the
/// `files` of an earlier run so that a run failing now leaves none that could pass for its.
void prepare_output_folder(const std::filesystem::path& folder, std::span<const char* const> files);
/// Removes `files` from `folder`, ignoring errors (after a failed run).
void remove_files(const std::filesystem::path& folder, std::span<const char* const> files) noexcept;

}  // namespace legsync::cli
