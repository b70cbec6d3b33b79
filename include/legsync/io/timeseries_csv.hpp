// timeseries.csv (SCENARIO.md, "Result files"): shortest round-trip doubles, one write.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "legsync/sim/output_row.hpp"

namespace legsync {

/// The CSV text: the header of kTimeseriesColumns, then one line per row, every number the
/// shortest decimal that reads back to the same double (std::to_chars). A non-finite number
/// is refused (OutputError naming its column, its row and t): no NaN reaches a result file.
[[nodiscard]] std::string format_timeseries_csv(std::span<const OutputRow> rows);

/// Writes format_timeseries_csv(rows) atomically to `path` (OutputError on failure, and
/// nothing written for a non-finite number). From 2048 rows, on machines of two or more cores,
/// a second thread formats the later half (of each 16384 rows) while the caller formats and
/// writes the first: the same bytes in about half the time (docs/performance.md).
void write_timeseries_csv(const std::filesystem::path& path, std::span<const OutputRow> rows);

}  // namespace legsync
