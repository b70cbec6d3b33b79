#include "legsync/io/timeseries_csv.hpp"

#include <algorithm>
#include <charconv>
#include <memory>
#include <span>
#include <string_view>

#include "legsync/io/atomic_file.hpp"
#include "timeseries_rows.hpp"

namespace legsync {
namespace {

std::string header_line() {
  std::string text;
  for (std::size_t i = 0; i < kTimeseriesColumns.size(); ++i) {
    if (i > 0) text += ',';
    text += kTimeseriesColumns[i];
  }
  text += '\n';
  return text;
}

/// The longest number std::to_chars writes for a double ("-2.2250738585072014e-308", 24
/// characters), plus its separator.
constexpr std::size_t kMaxNumberChars = 25;
constexpr std::size_t kMaxLineChars = kTimeseriesColumns.size() * kMaxNumberChars;

/// One row as a CSV line at `out` (at least kMaxLineChars free), every number the shortest
/// decimal that reads back to the same double (std::to_chars); returns the end.
char* format_row(const OutputRow& row, char* out) noexcept {
  const auto values = row_values(row);
  for (std::size_t i = 0; i < values.size(); ++i) {
    out = std::to_chars(out, out + kMaxNumberChars, io_detail::clean_zero(values[i])).ptr;
    *out++ = i + 1 < values.size() ? ',' : '\n';
  }
  return out;
}

/// The rows are formatted into this much memory at a time and written from it: a buffer that
/// stays in cache, allocated once per file. Formatting a whole file into fresh memory costs a
/// page fault per 4 KiB touched (measured: 1900 faults, about 35 us each on a virtual machine,
/// more than the formatting itself), and writing the text from memory that is hot does not.
constexpr std::size_t kChunkChars = 256 * 1024;

}  // namespace

std::string format_timeseries_csv(std::span<const OutputRow> rows) {
  io_detail::check_rows_finite(rows, "timeseries.csv", true);
  std::string text = header_line();
  // About 20 characters per number: reserve once, so the formatting never reallocates.
  text.reserve(text.size() + rows.size() * kTimeseriesColumns.size() * 21);
  char line[kMaxLineChars];
  for (const OutputRow& row : rows) text.append(line, format_row(row, line));
  return text;
}

void write_timeseries_csv(const std::filesystem::path& path, std::span<const OutputRow> rows) {
  // One thread: on two cores shared with other work, a second formatting thread bought less
  // than the fresh memory it needed cost (docs/performance.md, "The CSV").
  // Before the file is opened: nothing is left behind.
  io_detail::check_rows_finite(rows, "timeseries.csv", true);
  AtomicFileWriter file(path);
  file.write(header_line());
  const std::unique_ptr<char[]> chunk(new char[kChunkChars]);
  char* out = chunk.get();
  for (const OutputRow& row : rows) {
    if (static_cast<std::size_t>(out - chunk.get()) > kChunkChars - kMaxLineChars) {
      file.write(std::string_view(chunk.get(), static_cast<std::size_t>(out - chunk.get())));
      out = chunk.get();
    }
    out = format_row(row, out);
  }
  file.write(std::string_view(chunk.get(), static_cast<std::size_t>(out - chunk.get())));
  file.commit();
}

}  // namespace legsync
