// timeseries.csv: the contract's header, and doubles that read back exactly.
#include "legsync/io/timeseries_csv.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include "legsync/io/atomic_file.hpp"
#include "legsync/io/csv_table.hpp"
#include "legsync/io/gait_csv.hpp"
#include "test_rows.hpp"

namespace legsync {
namespace {

TEST(TimeseriesCsv, HeaderIsTheContractsColumns) {
  const std::string text = format_timeseries_csv({});
  EXPECT_EQ(text,
            "t,qd1,qd2,qm1,qm2,dqm1,dqm2,qs1,qs2,dqs1,dqs2,tau_m1,tau_m2,tau_s1,tau_s2,em1,em2,es1,es2,"
            "xd,yd,xm,ym,xs,ys,qrs1,qrs2\n");
}

TEST(TimeseriesCsv, DoublesRoundTripExactly) {
  std::vector<OutputRow> rows = test::random_rows(200, 1);
  rows[3].qm[0] = std::numeric_limits<double>::denorm_min();
  rows[4].qm[0] = std::numeric_limits<double>::max();
  rows[5].qm[0] = -0.0;
  const auto path =
      std::filesystem::temp_directory_path() / ("legsync-csv-test-" + std::to_string(::getpid()) + ".csv");
  write_timeseries_csv(path, rows);
  const CsvTable table = read_csv_table(path);
  std::filesystem::remove(path);
  ASSERT_EQ(table.rows(), rows.size());
  ASSERT_EQ(table.columns.size(), kTimeseriesColumns.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto values = row_values(rows[i]);
    for (std::size_t c = 0; c < values.size(); ++c) {
      ASSERT_EQ(table.values[c][i], values[c]) << "row " << i << " column " << table.columns[c];
    }
  }
}

TEST(TimeseriesCsv, TheFileIsTheFormattedTextAcrossChunks) {
  // 20000 rows of about 500 characters: 10 MB, many of the writer's 256 KiB chunks; every
  // number as std::to_chars writes it (shortest round trip, "-0" as "0").
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> value(-10.0, 10.0);
  const std::vector<OutputRow> rows = test::rows_from(20000, [&](std::size_t i) {
    return Vector2{value(rng), i % 7 == 0 ? -0.0 : value(rng)};
  });
  const auto path =
      std::filesystem::temp_directory_path() / ("legsync-csv-chunks-" + std::to_string(::getpid()) + ".csv");
  write_timeseries_csv(path, rows);
  std::ifstream in(path, std::ios::binary);
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  const std::string text = format_timeseries_csv(rows);
  ASSERT_GT(text.size(), 9'000'000u);
  EXPECT_TRUE(file == text) << "the file (" << file.size() << " bytes) is not the formatted text ("
                            << text.size() << " bytes)";
  // The first data line, by hand: t = 0, then to_chars of each value.
  const auto values = row_values(rows[0]);
  std::string line = "0";
  for (std::size_t c = 1; c < values.size(); ++c) {
    char buffer[32];
    line += ',';
    line.append(buffer,
                std::to_chars(buffer, buffer + sizeof buffer, values[c] == 0.0 ? 0.0 : values[c]).ptr);
  }
  const std::size_t first = text.find('\n') + 1;
  EXPECT_EQ(text.substr(first, line.size() + 1), line + "\n");
  EXPECT_EQ(text.find("-0,"), std::string::npos);
}

TEST(TimeseriesCsv, TheFileIsTheFormattedTextWhereverTheSecondThreadTakesOver) {
  // From 2048 rows the later half of each segment of 16384 rows is formatted on a second thread
  // and written after the first half: at every size around those and an odd one, the file is
  // the text, row for row (a last segment too short for two threads, one just long enough).
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> value(-1e3, 1e3);
  for (const std::size_t count :
       {1u, 2u, 2047u, 2048u, 2049u, 4097u, 16384u, 16385u, 18431u, 18432u, 35001u}) {
    const std::vector<OutputRow> rows = test::rows_from(count, [&](std::size_t i) {
      return Vector2{value(rng), static_cast<double>(i)};
    });
    const auto path =
        std::filesystem::temp_directory_path() / ("legsync-csv-split-" + std::to_string(::getpid()) + ".csv");
    write_timeseries_csv(path, rows);
    const CsvTable table = read_csv_table(path);
    std::ifstream in(path, std::ios::binary);
    const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::filesystem::remove(path);
    EXPECT_TRUE(file == format_timeseries_csv(rows)) << count << " rows";
    ASSERT_EQ(table.rows(), count);
    // Every row in its place: the second column of each vector counts the rows.
    for (std::size_t i = 0; i < count; ++i) {
      ASSERT_EQ(table.column("qd2")[i], static_cast<double>(i)) << count << " rows, row " << i;
      ASSERT_EQ(table.column("qrs1")[i], rows[i].qrs[0]) << count << " rows, row " << i;
    }
  }
}

TEST(TimeseriesCsv, NonFiniteNumbersAreRefusedNamingTheColumnAndRowAndNothingIsWritten) {
  std::vector<OutputRow> rows(5);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].t = 0.25 * static_cast<double>(i);
  const auto path =
      std::filesystem::temp_directory_path() / ("legsync-csv-nan-" + std::to_string(::getpid()) + ".csv");
  struct Case {
    double* cell;
    double value;
    const char* column;
    const char* row;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const Case& c :
       {Case{&rows[2].qs[0], nan, "column qs1,", "row 3 (line 4 of the file, t = 0.5 s)"},
        Case{&rows[4].tau_m[1], -inf, "column tau_m2,", "row 5 (line 6 of the file, t = 1 s)"},
        Case{&rows[0].t, inf, "column t,", "row 1 (line 2"}}) {
    SCOPED_TRACE(c.column);
    const double saved = *c.cell;
    *c.cell = c.value;
    try {
      (void)format_timeseries_csv(rows);
      ADD_FAILURE() << "formatted a non-finite number";
    } catch (const OutputError& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find(c.column), std::string::npos) << message;
      EXPECT_NE(message.find(c.row), std::string::npos) << message;
    }
    EXPECT_THROW(write_timeseries_csv(path, rows), OutputError);
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_FALSE(std::filesystem::exists(temporary_path_for(path)));
    *c.cell = saved;
  }
  // The same rows, every number finite again, are written.
  EXPECT_NO_THROW(write_timeseries_csv(path, rows));
  EXPECT_TRUE(std::filesystem::exists(path));
  std::filesystem::remove(path);
}

TEST(GaitCsv, NonFiniteNumbersAreRefusedNamingTheColumnAndRow) {
  SimulationResult result;
  result.rows.resize(3);
  result.gait.resize(3);
  for (std::size_t i = 0; i < 3; ++i) result.rows[i].t = 0.5 * static_cast<double>(i);
  result.has_other_leg = true;
  EXPECT_NO_THROW((void)format_gait_csv(result));
  result.gait[1].period = std::numeric_limits<double>::quiet_NaN();
  try {
    (void)format_gait_csv(result);
    ADD_FAILURE() << "formatted a NaN";
  } catch (const OutputError& error) {
    EXPECT_NE(
        std::string(error.what()).find("gait.csv: column period, row 2 (line 3 of the file, t = 0.5 s)"),
        std::string::npos)
        << error.what();
  }
  result.gait[1].period = 1.0;
  result.gait[2].other_leg_q[1] = std::numeric_limits<double>::infinity();
  try {
    (void)format_gait_csv(result);
    ADD_FAILURE() << "formatted an infinity";
  } catch (const OutputError& error) {
    EXPECT_NE(std::string(error.what()).find("column qo2, row 3"), std::string::npos) << error.what();
  }
}

TEST(TimeseriesCsv, UnwritablePathIsAnErrorAndLeavesNothing) {
  const auto folder = std::filesystem::temp_directory_path() / "legsync-no-such-folder" / "deeper";
  EXPECT_THROW(write_timeseries_csv(folder / "timeseries.csv", {}), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(folder));
}

TEST(CsvTable, RefusesCellsThatAreNotNumbersAndShortRows) {
  EXPECT_THROW((void)parse_csv_table("t,a\n0,1\n0.1,x\n"), CsvError);
  EXPECT_THROW((void)parse_csv_table("t,a\n0,1\n0.1\n"), CsvError);
  EXPECT_THROW((void)parse_csv_table(""), CsvError);
  try {
    (void)parse_csv_table("t,a\n0,1\n0.1,1e\n", "f.csv");
  } catch (const CsvError& error) {
    EXPECT_NE(std::string(error.what()).find("f.csv:3"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("\"a\""), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace legsync
