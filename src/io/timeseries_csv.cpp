#include "legsync/io/timeseries_csv.hpp"

#include <algorithm>
#include <charconv>
#include <memory>
#include <span>
#include <string_view>
#include <system_error>
#include <thread>

#include "legsync/io/atomic_file.hpp"
#include "legsync/sim/large_page_allocator.hpp"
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

namespace {

/// Below this many rows the file is formatted on one thread: a thread's start (tens of us) and
/// its text's memory would cost more than the half of the formatting it takes over.
constexpr std::size_t kTwoThreadRows = 2048;
/// The rows are formatted on two threads this many at a time, so that the second thread's text
/// is at most half of it (5.5 MB), however long the run: an hour's rows at 1 ms are 0.8 GB
/// themselves, and their later half's text would be as much again.
constexpr std::size_t kSegmentRows = 16384;

/// Text for up to `rows` lines in memory of LargePageAllocator, at least one huge page of it:
/// a page fault per 2 MiB, where 4 KiB pages would fault 500 times (about 6 ms on this
/// project's virtual machines, more than a second thread saves on a small file).
class RowsText {
 public:
  explicit RowsText(std::size_t rows)
      : capacity_(std::max(rows * kMaxLineChars, memory_detail::kHugePageBytes)),
        begin_(LargePageAllocator<char>().allocate(capacity_)),
        end_(begin_) {}
  RowsText(const RowsText&) = delete;
  RowsText& operator=(const RowsText&) = delete;
  ~RowsText() { LargePageAllocator<char>().deallocate(begin_, capacity_); }

  /// Replaces the text with `rows` (no more than the constructor's count).
  void format(std::span<const OutputRow> rows) noexcept {
    end_ = begin_;
    for (const OutputRow& row : rows) end_ = format_row(row, end_);
  }
  [[nodiscard]] std::string_view text() const noexcept {
    return {begin_, static_cast<std::size_t>(end_ - begin_)};
  }

 private:
  std::size_t capacity_;
  char* begin_;
  char* end_;
};

/// Formats rows a chunk at a time into one buffer that stays in cache, and writes each chunk.
class ChunkWriter {
 public:
  explicit ChunkWriter(AtomicFileWriter& file) : file_(file), chunk_(new char[kChunkChars]) {}

  void write(std::span<const OutputRow> rows) {
    char* out = chunk_.get();
    for (const OutputRow& row : rows) {
      if (static_cast<std::size_t>(out - chunk_.get()) > kChunkChars - kMaxLineChars) {
        file_.write(std::string_view(chunk_.get(), static_cast<std::size_t>(out - chunk_.get())));
        out = chunk_.get();
      }
      out = format_row(row, out);
    }
    file_.write(std::string_view(chunk_.get(), static_cast<std::size_t>(out - chunk_.get())));
  }

 private:
  AtomicFileWriter& file_;
  std::unique_ptr<char[]> chunk_;
};

}  // namespace

void write_timeseries_csv(const std::filesystem::path& path, std::span<const OutputRow> rows) {
  // Before the file is opened: nothing is left behind.
  io_detail::check_rows_finite(rows, "timeseries.csv", true);
  AtomicFileWriter file(path);
  file.write(header_line());
  ChunkWriter chunks(file);
  if (rows.size() < kTwoThreadRows || std::thread::hardware_concurrency() < 2) {
    chunks.write(rows);
    file.commit();
    return;
  }
  // The formatting is the file's cost (docs/performance.md, "The CSV"). In each segment a
  // second thread formats the later half into memory while this one formats and writes the
  // first; then the later half is written.
  const std::size_t largest_segment = std::min(rows.size(), kSegmentRows);
  RowsText later_text(largest_segment - largest_segment / 2);
  for (std::size_t begin = 0; begin < rows.size(); begin += kSegmentRows) {
    const std::span<const OutputRow> segment =
        rows.subspan(begin, std::min(kSegmentRows, rows.size() - begin));
    if (segment.size() < kTwoThreadRows) {
      chunks.write(segment);
      continue;
    }
    const std::size_t split = segment.size() / 2;
    const std::span<const OutputRow> later = segment.subspan(split);
    {
      std::jthread helper;  // joined before later_text is read or freed, also when a write throws
      try {
        helper = std::jthread([&later_text, later] { later_text.format(later); });
      } catch (const std::system_error&) {
        // No thread to be had (a process at its limit): the same text, on this one.
      }
      chunks.write(segment.first(split));
      if (!helper.joinable()) later_text.format(later);
    }
    file.write(later_text.text());
  }
  file.commit();
}

}  // namespace legsync
