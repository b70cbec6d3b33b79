#include "timeseries_rows.hpp"

#include <cmath>
#include <span>
#include <sstream>

#include "legsync/io/atomic_file.hpp"

namespace legsync::io_detail {

void check_rows_finite(std::span<const OutputRow> rows, std::string_view file, bool csv_line) {
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto values = row_values(rows[i]);
    for (std::size_t c = 0; c < values.size(); ++c) {
      if (std::isfinite(values[c])) continue;
      // to_chars would write "nan" or "inf", which other tools read as they please.
      std::ostringstream message;
      message.precision(17);
      message << file << ": column " << kTimeseriesColumns[c] << ", row " << i + 1 << " (";
      if (csv_line) message << "line " << i + 2 << " of the file, ";
      message << "t = " << rows[i].t << " s): the value is " << values[c]
              << "; a result file never holds a non-finite number";
      throw OutputError(message.str());
    }
  }
}

}  // namespace legsync::io_detail
