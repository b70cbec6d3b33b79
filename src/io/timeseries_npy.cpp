#include "legsync/io/timeseries_npy.hpp"

#include <bit>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "legsync/io/atomic_file.hpp"
#include "timeseries_rows.hpp"

namespace legsync {
namespace {

static_assert(sizeof(double) == 8 && std::numeric_limits<double>::is_iec559,
              "the file's doubles are IEEE 754");

/// The records are copied into this much memory at a time and written from it: memory that
/// stays in cache, as in timeseries_csv.cpp, rather than a copy of the whole file.
constexpr std::size_t kChunkBytes = 256 * 1024;
constexpr std::size_t kRecordBytes = kTimeseriesColumns.size() * sizeof(double);
constexpr std::size_t kRecordsPerChunk = kChunkBytes / kRecordBytes;

}  // namespace

std::string timeseries_npy_header(std::size_t rows) {
  // numpy.lib.format, version 1.0: "\x93NUMPY", 1, 0, the dictionary's length (2 bytes,
  // little-endian), then the dictionary as a Python literal, ended by '\n' and padded with
  // spaces so that the data start at a multiple of 64 bytes.
  const char byte_order = std::endian::native == std::endian::little ? '<' : '>';
  std::string dictionary = "{'descr': [";
  for (std::size_t c = 0; c < kTimeseriesColumns.size(); ++c) {
    if (c > 0) dictionary += ", ";
    dictionary += "('";
    dictionary += kTimeseriesColumns[c];
    dictionary += "', '";
    dictionary += byte_order;
    dictionary += "f8')";
  }
  dictionary += "], 'fortran_order': False, 'shape': (" + std::to_string(rows) + ",), }";
  constexpr std::size_t kPrefixBytes = 10;  // magic (6), version (2), length (2)
  const std::size_t unpadded = kPrefixBytes + dictionary.size() + 1;
  dictionary.append((64 - unpadded % 64) % 64, ' ');
  dictionary += '\n';
  const std::size_t length = dictionary.size();  // under 65536 for any row count: version 1.0

  std::string header = "\x93NUMPY";
  header += '\x01';
  header += '\x00';
  header += static_cast<char>(length & 0xff);
  header += static_cast<char>(length >> 8);
  return header + dictionary;
}

void write_timeseries_npy(const std::filesystem::path& path, std::span<const OutputRow> rows) {
  io_detail::check_rows_finite(rows, "timeseries.npy", false);  // before the file is opened
  AtomicFileWriter file(path);
  file.write(timeseries_npy_header(rows.size()));
  const std::unique_ptr<double[]> chunk(new double[kRecordsPerChunk * kTimeseriesColumns.size()]);
  std::size_t in_chunk = 0;
  const auto flush = [&] {
    file.write(std::string_view(reinterpret_cast<const char*>(chunk.get()), in_chunk * kRecordBytes));
    in_chunk = 0;
  };
  for (const OutputRow& row : rows) {
    const auto values = row_values(row);
    double* record = chunk.get() + in_chunk * kTimeseriesColumns.size();
    for (std::size_t c = 0; c < values.size(); ++c) record[c] = io_detail::clean_zero(values[c]);
    if (++in_chunk == kRecordsPerChunk) flush();
  }
  flush();
  file.commit();
}

}  // namespace legsync
