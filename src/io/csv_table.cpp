#include "legsync/io/csv_table.hpp"

#include <charconv>
#include <fstream>
#include <sstream>

namespace legsync {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

template <class Callback>
void for_each_field(std::string_view line, Callback&& callback) {
  std::size_t index = 0;
  for (;;) {
    const std::size_t comma = line.find(',');
    callback(index++, trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
}

}  // namespace

const std::vector<double>& CsvTable::column(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return values[i];
  }
  throw CsvError("no column \"" + std::string(name) + "\"");
}

CsvTable parse_csv_table(std::string_view text, std::string_view source) {
  CsvTable table;
  std::size_t line_number = 0;
  bool header = true;
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    const std::string_view line = trim(text.substr(0, end));
    text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
    ++line_number;
    if (line.empty()) continue;
    const std::string where = std::string(source) + ":" + std::to_string(line_number);
    if (header) {
      for_each_field(line, [&](std::size_t, std::string_view name) { table.columns.emplace_back(name); });
      table.values.resize(table.columns.size());
      header = false;
      continue;
    }
    std::size_t count = 0;
    for_each_field(line, [&](std::size_t index, std::string_view field) {
      count = index + 1;
      if (index >= table.columns.size()) return;
      double value = 0.0;
      const auto result = std::from_chars(field.data(), field.data() + field.size(), value);
      if (result.ec != std::errc() || result.ptr != field.data() + field.size()) {
        throw CsvError(where + ": column \"" + table.columns[index] + "\": \"" + std::string(field) +
                       "\" is not a number");
      }
      table.values[index].push_back(value);
    });
    if (count != table.columns.size()) {
      throw CsvError(where + ": " + std::to_string(count) + " fields, expected " +
                     std::to_string(table.columns.size()) + " (as in the header)");
    }
  }
  if (header) throw CsvError(std::string(source) + ": empty file, expected a header line");
  return table;
}

CsvTable read_csv_table(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CsvError("cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return parse_csv_table(text.str(), path.string());
}

}  // namespace legsync
