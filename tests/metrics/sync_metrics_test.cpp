// Settling times exactly as SCENARIO.md defines them.
#include "legsync/metrics/sync_metrics.hpp"

#include <gtest/gtest.h>

namespace legsync {
namespace {

TEST(SettlingTime, FirstRowAfterTheLastOneAtOrAboveTheTolerance) {
  const std::vector<double> t{0.0, 0.1, 0.2, 0.3, 0.4};
  EXPECT_EQ(settling_time(t, std::vector<double>{0.5, 0.2, 0.05, 0.01, 0.0}, 0.1), 0.2);
  // Equal to the tolerance counts as not yet within it.
  EXPECT_EQ(settling_time(t, std::vector<double>{0.5, 0.1, 0.05, 0.01, 0.0}, 0.1), 0.2);
  // A late excursion moves it.
  EXPECT_EQ(settling_time(t, std::vector<double>{0.5, 0.0, 0.0, -0.2, 0.0}, 0.1), 0.4);
  // No row at or above: 0; the last row above: never (nullopt).
  EXPECT_EQ(settling_time(t, std::vector<double>{0.0, 0.0, 0.0, 0.0, 0.0}, 0.1), 0.0);
  EXPECT_EQ(settling_time(t, std::vector<double>{0.0, 0.0, 0.0, 0.0, 0.3}, 0.1), std::nullopt);
}

TEST(SettlingTime, ToleranceIsAFractionOfHalfThePeakToPeakRange) {
  EXPECT_DOUBLE_EQ(amplitude_tolerance(std::vector<double>{-1.0, 3.0, 0.5}, 0.01), 0.02);
  EXPECT_EQ(amplitude_tolerance(std::vector<double>{}, 0.01), 0.0);
}

TEST(RunMetrics, RmsAndPeaksOverRows) {
  std::vector<OutputRow> rows(4);
  for (int i = 0; i < 4; ++i) {
    OutputRow& r = rows[static_cast<std::size_t>(i)];
    r.t = 0.1 * i;
    r.qd = {std::sin(i), 0.5 * i};
    r.qrs = {static_cast<double>(i), -static_cast<double>(i)};
    r.es = {i == 0 ? 1.0 : 0.0, 0.5};
    r.em = {0.0, i == 3 ? 1.0 : 0.0};
    r.tau_m = {-2.0 * i, 1.0};
    r.tau_s = {1.0, i == 2 ? -7.0 : 0.0};
  }
  const RunMetrics m = compute_metrics(rows, 0.01);
  EXPECT_DOUBLE_EQ(m.rms_es[0], 0.5);  // sqrt(1 / 4)
  EXPECT_DOUBLE_EQ(m.rms_es[1], 0.5);
  EXPECT_DOUBLE_EQ(m.rms_em[1], 0.5);
  EXPECT_DOUBLE_EQ(m.max_abs_tau_m[0], 6.0);
  EXPECT_DOUBLE_EQ(m.max_abs_tau_s[1], 7.0);
  EXPECT_DOUBLE_EQ(m.sync_tolerance[0], 0.015);  // qrs1 spans [0, 3]
  EXPECT_EQ(m.sync_time[0], 0.1);
  EXPECT_EQ(m.sync_time[1], std::nullopt);
  EXPECT_EQ(m.tracking_time[0], 0.0);
  EXPECT_EQ(m.tracking_time[1], std::nullopt);
}

}  // namespace
}  // namespace legsync
