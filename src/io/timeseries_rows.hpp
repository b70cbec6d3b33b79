// What timeseries.csv and timeseries.npy share: a result file never holds a non-finite number.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "legsync/sim/output_row.hpp"

namespace legsync::io_detail {

/// Throws OutputError naming `file`, the column, the row (1-based; with the CSV's line when
/// `csv_line` is set) and t for the first non-finite value of `rows`; to be called before the
/// file is opened, so that nothing is left behind.
void check_rows_finite(std::span<const OutputRow> rows, std::string_view file, bool csv_line);

/// +0.0 for -0.0: the same value, and the same file whichever sign the zero had.
[[nodiscard]] inline double clean_zero(double value) noexcept { return value == 0.0 ? 0.0 : value; }

}  // namespace legsync::io_detail
