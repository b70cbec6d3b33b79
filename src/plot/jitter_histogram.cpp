#include "legsync/plot/jitter_histogram.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <locale>
#include <sstream>
#include <vector>

#include "gnuplot.hpp"

namespace legsync {
namespace {

using plot_detail::gnuplot_path;
using plot_detail::gnuplot_string;
using plot_detail::number;

constexpr int kBins = 60;
// Log bins cannot start at 0: jitter below 10 ns (the clock counts nanoseconds) is counted in
// the first bin.
constexpr double kFloorUs = 0.01;
constexpr const char* kBarColour = "#1f5fbf";
constexpr std::array<const char*, 3> kMarkColours = {"#2ca02c", "#f28e2b", "#d0202a"};
constexpr std::array<const char*, 3> kMarkNames = {"p50", "p99", "max"};

std::string rounded(double value) {
  std::array<char, 32> buffer{};
  std::snprintf(buffer.data(), buffer.size(), "%.4g", value);
  return buffer.data();
}

struct Series {
  std::vector<double> sorted;
  std::array<double, 3> marks{};  // p50, p99, max
  double low = kFloorUs, high = 1.0;
};

/// The nearest-rank percentile q of sorted values.
double percentile(const std::vector<double>& sorted, double q) {
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

Series summarize(std::span<const double> values, const char* name) {
  if (values.empty()) throw FigureError(std::string("no ") + name + " to draw a histogram of");
  Series s;
  s.sorted.assign(values.begin(), values.end());
  for (const double v : s.sorted) {
    if (!std::isfinite(v)) throw FigureError(std::string("a ") + name + " value is not finite");
  }
  std::sort(s.sorted.begin(), s.sorted.end());
  s.marks = {percentile(s.sorted, 0.5), percentile(s.sorted, 0.99), s.sorted.back()};
  // Whole decades around the data, so the bins fall on round numbers.
  s.low = std::pow(10.0, std::floor(std::log10(std::max(kFloorUs, s.sorted.front()))));
  s.high = std::pow(10.0, std::ceil(std::log10(std::max(s.low * 10.0, s.sorted.back() * 1.0001))));
  return s;
}

/// "left right count" per non-empty bin, the bins log-spaced over [low, high].
std::string bins_text(const Series& s) {
  std::vector<long> counts(kBins, 0);
  const double span = std::log(s.high / s.low);
  for (const double v : s.sorted) {
    const double position = std::log(std::max(v, s.low) / s.low) / span * kBins;
    const int bin = std::clamp(static_cast<int>(position), 0, kBins - 1);
    ++counts[static_cast<std::size_t>(bin)];
  }
  std::string text;
  for (int b = 0; b < kBins; ++b) {
    const long count = counts[static_cast<std::size_t>(b)];
    if (count == 0) continue;
    const double left = s.low * std::exp(span * b / kBins);
    const double right = s.low * std::exp(span * (b + 1) / kBins);
    text += number(left) + ' ' + number(right) + ' ' + std::to_string(count) + '\n';
  }
  return text;
}

}  // namespace

std::filesystem::path write_jitter_histogram(std::span<const double> period_jitter_us,
                                             std::span<const double> wake_latency_us,
                                             const std::string& title, const std::filesystem::path& png,
                                             const FigureOptions& options) {
  if (options.width < 100 || options.height < 100 || options.width > 20000 || options.height > 20000) {
    throw FigureError("figure size " + std::to_string(options.width) + "x" + std::to_string(options.height) +
                      " px: expected 100 to 20000 px each way");
  }
  const std::array<Series, 2> series = {summarize(period_jitter_us, "period jitter"),
                                        summarize(wake_latency_us, "wake-up latency")};
  const std::array<std::string, 2> panel_titles = {"(a) period jitter |T - T_{nominal}| of each tick",
                                                   "(b) wake-up latency (wake-up - deadline) of each tick"};
  const std::array<std::string, 2> x_labels = {"|T - T_{nominal}| [µs]", "latency [µs]"};

  std::error_code error;
  if (!png.parent_path().empty()) std::filesystem::create_directories(png.parent_path(), error);
  if (error) {
    throw FigureError("cannot create the figure directory " + png.parent_path().string() + ": " +
                      error.message());
  }
  const plot_detail::TemporaryDirectory work;
  plot_detail::PendingFigures pending;
  const std::filesystem::path drawn = pending.add(png);
  const std::filesystem::path data = work.path() / "jitter.dat";
  plot_detail::write_text_file(data, bins_text(series[0]) + "\n\n" + bins_text(series[1]));

  const double scale = std::min(options.width / 1600.0, options.height / 700.0);
  const int font = std::max(8, static_cast<int>(std::lround(14.0 * scale)));
  std::ostringstream script;
  script.imbue(std::locale::classic());
  script << plot_detail::script_head(options.width, options.height, font, drawn)
         << "set multiplot layout 1,2 title " << gnuplot_string(title) << " font '," << font + 2
         << "' noenhanced\n"
         << "set grid lc rgb '#d8d8d8'\n"
         << "set logscale xy\n"
         << "set ylabel 'ticks'\n"
         << "set yrange [0.5:*]\n"
         << "set key top right Left reverse opaque box samplen 2\n"
         << "set style fill solid 0.6 border lc rgb '" << kBarColour << "'\n";
  for (int panel = 0; panel < 2; ++panel) {
    const Series& s = series[static_cast<std::size_t>(panel)];
    script << "set title " << gnuplot_string(panel_titles[static_cast<std::size_t>(panel)]) << "\n"
           << "set xlabel " << gnuplot_string(x_labels[static_cast<std::size_t>(panel)]) << "\n"
           << "set xrange [" << number(s.low) << ":" << number(s.high) << "]\n"
           << "unset arrow\n";
    for (std::size_t m = 0; m < 3; ++m) {
      const double x = std::max(s.marks[m], s.low);
      script << "set arrow " << m + 1 << " from first " << number(x) << ", graph 0 to first " << number(x)
             << ", graph 1 nohead dt " << m + 2 << " lw 2 lc rgb '" << kMarkColours[m] << "' front\n";
    }
    script << "plot " << gnuplot_path(data) << " index " << panel
           << " using (sqrt($1*$2)):3:1:2:(0.5):3 with boxxyerror lc rgb '" << kBarColour << "' title "
           << gnuplot_string(std::to_string(s.sorted.size()) + " ticks");
    for (std::size_t m = 0; m < 3; ++m) {
      script << ", NaN with lines dt " << m + 2 << " lw 2 lc rgb '" << kMarkColours[m] << "' title "
             << gnuplot_string(std::string(kMarkNames[m]) + " " + rounded(s.marks[m]) + " µs");
    }
    script << "\n";
  }
  script << "unset multiplot\n";
  plot_detail::draw(options, script.str(), png.filename().string(), drawn, work.path());
  return pending.commit_all().front();
}

}  // namespace legsync
