#include "legsync/io/timeseries_files.hpp"

#include "legsync/io/timeseries_csv.hpp"
#include "legsync/io/timeseries_npy.hpp"

namespace legsync {

std::optional<TimeseriesFormat> timeseries_format_from_string(std::string_view name) noexcept {
  if (name == "csv") return TimeseriesFormat::csv;
  if (name == "npy") return TimeseriesFormat::npy;
  if (name == "both") return TimeseriesFormat::both;
  return std::nullopt;
}

namespace {
bool writes_csv(TimeseriesFormat format) noexcept { return format != TimeseriesFormat::npy; }
bool writes_npy(TimeseriesFormat format) noexcept { return format != TimeseriesFormat::csv; }
}  // namespace

std::vector<std::string_view> timeseries_files(TimeseriesFormat format) {
  std::vector<std::string_view> files;
  if (writes_csv(format)) files.push_back(kTimeseriesFileNames[0]);
  if (writes_npy(format)) files.push_back(kTimeseriesFileNames[1]);
  return files;
}

void write_timeseries_files(const std::filesystem::path& folder, std::span<const OutputRow> rows,
                            TimeseriesFormat format) {
  if (writes_csv(format)) write_timeseries_csv(folder / kTimeseriesFileNames[0], rows);
  if (writes_npy(format)) write_timeseries_npy(folder / kTimeseriesFileNames[1], rows);
}

}  // namespace legsync
