// Which time series files a run writes: timeseries.csv (the contract's), timeseries.npy, or both.
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "legsync/sim/output_row.hpp"

namespace legsync {

enum class TimeseriesFormat {
  csv,   ///< timeseries.csv (SCENARIO.md, "Result files"), the default
  npy,   ///< timeseries.npy only (timeseries_npy.hpp)
  both,  ///< both files
};

/// "csv", "npy" or "both"; nullopt for anything else.
[[nodiscard]] std::optional<TimeseriesFormat> timeseries_format_from_string(std::string_view name) noexcept;

/// Every file name a format may write ("timeseries.csv", "timeseries.npy"), for the folders
/// that remove an earlier run's results.
inline constexpr std::string_view kTimeseriesFileNames[] = {"timeseries.csv", "timeseries.npy"};

/// The file names `format` writes, in the order they are written.
[[nodiscard]] std::vector<std::string_view> timeseries_files(TimeseriesFormat format);

/// Writes `format`'s files into `folder` (each atomically; OutputError as the writers say).
void write_timeseries_files(const std::filesystem::path& folder, std::span<const OutputRow> rows,
                            TimeseriesFormat format);

}  // namespace legsync
