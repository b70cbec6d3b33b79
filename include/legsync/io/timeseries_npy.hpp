// timeseries.npy: timeseries.csv's rows as a NumPy array file, for runs whose output must not
// cost more than they do (docs/scenario-extensions.md, "Result files").
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "legsync/sim/output_row.hpp"

namespace legsync {

/// The .npy header (format version 1.0) of `rows` records: the magic string, the version, the
/// header's length and the dictionary `{'descr': [('t', '<f8'), ('qd1', '<f8'), ...],
/// 'fortran_order': False, 'shape': (rows,), }`, one float64 field per column of
/// kTimeseriesColumns in its order ('>f8' on a big-endian machine), padded with spaces and a
/// newline to a multiple of 64 bytes, as numpy.lib.format writes it.
[[nodiscard]] std::string timeseries_npy_header(std::size_t rows);

/// Writes `rows` atomically to `path`: timeseries_npy_header, then each row's 27 doubles in
/// the machine's byte order, exactly the values timeseries.csv holds (-0.0 as +0.0), so that
/// `numpy.load(path)["qs1"]` is the CSV's column qs1. A non-finite number is refused before the
/// file is opened (OutputError naming its column, its row and t); so is any write failure.
void write_timeseries_npy(const std::filesystem::path& path, std::span<const OutputRow> rows);

}  // namespace legsync
