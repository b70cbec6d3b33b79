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

std::vector<std::string_view> timeseries_files(TimeseriesFormat format) {
  switch (format) {
    case TimeseriesFormat::csv:
      return {kTimeseriesFileNames[0]};
    case TimeseriesFormat::npy:
      return {kTimeseriesFileNames[1]};
    case TimeseriesFormat::both:
      break;
  }
  return {kTimeseriesFileNames[0], kTimeseriesFileNames[1]};
}

void write_timeseries_files(const std::filesystem::path& folder, const std::vector<OutputRow>& rows,
                            TimeseriesFormat format) {
  if (format != TimeseriesFormat::npy) write_timeseries_csv(folder / kTimeseriesFileNames[0], rows);
  if (format != TimeseriesFormat::csv) write_timeseries_npy(folder / kTimeseriesFileNames[1], rows);
}

}  // namespace legsync
