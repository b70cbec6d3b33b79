// The timing of a real-time control loop (`legsync loop`) as a PNG histogram, drawn by
// gnuplot like the paper's figures (legsync/plot/figures.hpp).
#pragma once

#include <filesystem>
#include <span>
#include <string>

#include "legsync/plot/figures.hpp"

namespace legsync {

/// Writes `png`, two histograms side by side on log-log axes (counts against microseconds,
/// logarithmic bins so a long tail stays visible), each with its p50, p99 and max marked:
///  - (a) the period jitter |actual period - nominal period| of every tick after the first, us;
///  - (b) the wake-up latency, actual wake-up - deadline, of every tick, us.
/// `title` heads the figure (e.g. the rate and whether SCHED_FIFO was granted). The file
/// appears complete or not at all. Throws FigureError (gnuplot missing or failing, fewer
/// than one value in a series, a value that is not finite).
std::filesystem::path write_jitter_histogram(std::span<const double> period_jitter_us,
                                             std::span<const double> wake_latency_us,
                                             const std::string& title, const std::filesystem::path& png,
                                             const FigureOptions& options = {});

}  // namespace legsync
