// timeseries.npy: NumPy's format 1.0 (numpy.lib.format), and exactly timeseries.csv's numbers.
// NumPy itself reads the files in tests/python/test_legsync.py.
#include "legsync/io/timeseries_npy.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <regex>

#include "../common/npy.hpp"
#include "legsync/io/atomic_file.hpp"
#include "legsync/io/csv_table.hpp"
#include "legsync/io/timeseries_csv.hpp"
#include "test_rows.hpp"

namespace legsync {
namespace {

std::filesystem::path temporary(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("legsync-npy-" + name + "-" + std::to_string(::getpid()));
}

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A .npy file taken apart as numpy.lib.format.read_array_header_1_0 does.
struct NpyFile {
  std::string dictionary;
  std::size_t data_offset = 0;
};

NpyFile parse_header(const std::string& bytes) {
  NpyFile file;
  EXPECT_GE(bytes.size(), 10u);
  if (bytes.size() < 10) return file;
  EXPECT_EQ(bytes.substr(0, 6), "\x93NUMPY");
  EXPECT_EQ(bytes[6], '\x01');  // major version
  EXPECT_EQ(bytes[7], '\x00');  // minor version
  file.data_offset = test::npy_data_offset(bytes);
  const std::size_t length = file.data_offset - 10;
  EXPECT_LE(file.data_offset, bytes.size());
  file.dictionary = bytes.substr(10, length);
  return file;
}

using test::random_rows;

TEST(TimeseriesNpy, HeaderIsNumpysFormatOneWithAFloat64FieldPerColumn) {
  for (const std::size_t rows :
       {std::size_t{0}, std::size_t{1}, std::size_t{15001}, std::size_t{123456789}}) {
    SCOPED_TRACE(rows);
    const std::string header = timeseries_npy_header(rows);
    const NpyFile file = parse_header(header);
    EXPECT_EQ(file.data_offset, header.size());
    EXPECT_EQ(header.size() % 64, 0u) << "numpy aligns the data to 64 bytes";
    ASSERT_FALSE(file.dictionary.empty());
    EXPECT_EQ(file.dictionary.back(), '\n');
    // The dictionary, as Python's repr of numpy's header dictionary, then spaces.
    const std::regex layout(R"(\{'descr': \[(.*)\], 'fortran_order': False, 'shape': \((\d+),\), \} *\n)");
    std::smatch match;
    ASSERT_TRUE(std::regex_match(file.dictionary, match, layout)) << file.dictionary;
    EXPECT_EQ(match[2].str(), std::to_string(rows));
    const std::string fields = match[1].str();
    const std::regex field(R"(\('([a-z_0-9]+)', '([<>])f8'\))");
    std::vector<std::string> names;
    for (auto it = std::sregex_iterator(fields.begin(), fields.end(), field); it != std::sregex_iterator();
         ++it) {
      names.push_back((*it)[1].str());
      EXPECT_EQ((*it)[2].str(), std::endian::native == std::endian::little ? "<" : ">");
    }
    ASSERT_EQ(names.size(), kTimeseriesColumns.size());
    for (std::size_t c = 0; c < names.size(); ++c) EXPECT_EQ(names[c], kTimeseriesColumns[c]);
  }
}

TEST(TimeseriesNpy, TheRecordsAreTheCsvsNumbersBitForBitAcrossChunks) {
  // 20000 rows of 216 bytes: 4.3 MB, many of the writer's 256 KiB chunks.
  std::vector<OutputRow> rows = random_rows(20000, 3);
  rows[3].qm[0] = std::numeric_limits<double>::denorm_min();
  rows[4].qm[0] = std::numeric_limits<double>::max();
  rows[5].qm[0] = -0.0;
  rows[6].es[1] = -std::numeric_limits<double>::min();
  const auto npy = temporary("chunks.npy"), csv = temporary("chunks.csv");
  write_timeseries_npy(npy, rows);
  write_timeseries_csv(csv, rows);
  const std::string bytes = read_bytes(npy);
  const CsvTable table = read_csv_table(csv);
  std::filesystem::remove(npy);
  std::filesystem::remove(csv);
  const NpyFile file = parse_header(bytes);
  constexpr std::size_t kRecord = 27 * sizeof(double);
  ASSERT_EQ(bytes.size(), file.data_offset + rows.size() * kRecord);
  ASSERT_EQ(table.rows(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto values = row_values(rows[i]);
    for (std::size_t c = 0; c < values.size(); ++c) {
      double stored = 0.0;
      std::memcpy(&stored, bytes.data() + file.data_offset + i * kRecord + c * sizeof(double), sizeof stored);
      // The CSV's number, bit for bit (so -0.0 is +0.0 in both), and the row's value.
      ASSERT_EQ(std::bit_cast<std::uint64_t>(stored), std::bit_cast<std::uint64_t>(table.values[c][i]))
          << "row " << i << " column " << kTimeseriesColumns[c];
      ASSERT_EQ(stored, values[c]);
    }
  }
  double zero = -1.0;
  std::memcpy(&zero, bytes.data() + file.data_offset + 5 * kRecord + 3 * sizeof(double), sizeof zero);
  EXPECT_FALSE(std::signbit(zero)) << "-0.0 is written as +0.0, as in the CSV";
}

TEST(TimeseriesNpy, NoRowsIsAnEmptyArray) {
  const auto path = temporary("empty.npy");
  write_timeseries_npy(path, {});
  const std::string bytes = read_bytes(path);
  std::filesystem::remove(path);
  EXPECT_EQ(bytes, timeseries_npy_header(0));
}

TEST(TimeseriesNpy, NonFiniteNumbersAreRefusedNamingTheColumnAndRowAndNothingIsWritten) {
  std::vector<OutputRow> rows = random_rows(5, 4);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].t = 0.25 * static_cast<double>(i);
  const auto path = temporary("nan.npy");
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  struct Case {
    double* cell;
    double value;
    const char* expected;
  };
  for (const Case& c : {Case{&rows[2].qs[0], nan, "timeseries.npy: column qs1, row 3 (t = 0.5 s)"},
                        Case{&rows[4].tau_m[1], -inf, "timeseries.npy: column tau_m2, row 5 (t = 1 s)"}}) {
    SCOPED_TRACE(c.expected);
    const double saved = *c.cell;
    *c.cell = c.value;
    try {
      write_timeseries_npy(path, rows);
      ADD_FAILURE() << "wrote a non-finite number";
    } catch (const OutputError& error) {
      EXPECT_NE(std::string(error.what()).find(c.expected), std::string::npos) << error.what();
    }
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_FALSE(std::filesystem::exists(temporary_path_for(path)));
    *c.cell = saved;
  }
  EXPECT_NO_THROW(write_timeseries_npy(path, rows));
  EXPECT_EQ(std::filesystem::file_size(path), timeseries_npy_header(5).size() + 5 * 27 * sizeof(double));
  std::filesystem::remove(path);
}

TEST(TimeseriesNpy, AnUnwritableFolderIsAnErrorNamingTheFile) {
  const auto path = temporary("missing-folder") / "timeseries.npy";
  try {
    write_timeseries_npy(path, random_rows(3, 5));
    ADD_FAILURE() << "wrote into a folder that does not exist";
  } catch (const OutputError& error) {
    EXPECT_NE(std::string(error.what()).find("timeseries.npy"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(std::filesystem::exists(path.parent_path()));
}

}  // namespace
}  // namespace legsync
