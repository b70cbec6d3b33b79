#include "legsync/io/timeseries_csv.hpp"

#include <charconv>

#include "legsync/io/atomic_file.hpp"

namespace legsync {

std::string format_timeseries_csv(const std::vector<OutputRow>& rows) {
  std::string text;
  // About 20 characters per number: reserve once, so the formatting never reallocates.
  text.reserve((rows.size() + 1) * kTimeseriesColumns.size() * 24);
  for (std::size_t i = 0; i < kTimeseriesColumns.size(); ++i) {
    if (i > 0) text += ',';
    text += kTimeseriesColumns[i];
  }
  text += '\n';
  char buffer[32];
  for (const OutputRow& row : rows) {
    const auto values = row_values(row);
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i > 0) text += ',';
      // +0.0 for -0.0: the same value, and a cleaner file.
      const double value = values[i] == 0.0 ? 0.0 : values[i];
      const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
      text.append(buffer, result.ptr);
    }
    text += '\n';
  }
  return text;
}

void write_timeseries_csv(const std::filesystem::path& path, const std::vector<OutputRow>& rows) {
  write_file_atomically(path, format_timeseries_csv(rows));
}

}  // namespace legsync
