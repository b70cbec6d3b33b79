// A numeric CSV table with a header row: reference trajectories, result files, recordings.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace legsync {

/// A malformed table: names the file, line and column.
class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CsvTable {
  std::vector<std::string> columns;         ///< header names
  std::vector<std::vector<double>> values;  ///< values[column][row]

  [[nodiscard]] std::size_t rows() const noexcept { return values.empty() ? 0 : values.front().size(); }
  /// The column named `name`; CsvError when there is none.
  [[nodiscard]] const std::vector<double>& column(std::string_view name) const;
};

/// Parses comma-separated numbers under one header line; every row must have every column
/// and every cell must be a number (CsvError naming the line and column otherwise).
[[nodiscard]] CsvTable parse_csv_table(std::string_view text, std::string_view source = "csv");
[[nodiscard]] CsvTable read_csv_table(const std::filesystem::path& path);

}  // namespace legsync
