#include "legsync/plot/sweep_figures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <locale>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "gnuplot.hpp"
#include "legsync/sweep/run_sweep.hpp"

namespace legsync {
namespace {

using plot_detail::gnuplot_string;
using plot_detail::number;

// Viridis (perceptually uniform, readable in grey and by the colour-blind) for the sync time;
// greys for the cases without one.
constexpr const char* kPalette =
    "set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21918c', 0.75 '#5ec962', 1 '#fde725')\n";
constexpr const char* kNeverColour = "#cfcfcf";
constexpr const char* kNeverMarkColour = "#404040";
constexpr const char* kFailedColour = "#6e6e6e";
constexpr const char* kBarColour = "#21918c";
constexpr const char* kPointColour = "#3b528b";
// Tic labels on an axis at most: more values are labelled every k-th.
constexpr std::size_t kMaxTicLabels = 12;
// Cells are labelled with their sync time up to this many per axis.
constexpr std::size_t kMaxLabelledColumns = 14;
constexpr std::size_t kMaxLabelledRows = 20;

std::string rounded(double value, int digits = 4) {
  if (!std::isfinite(value)) return "?";
  std::array<char, 32> buffer{};
  std::snprintf(buffer.data(), buffer.size(), "%.*g", digits, value);
  return buffer.data();
}

/// A gnuplot double-quoted string of several lines ("\n" between them), for titles.
std::string lines_string(const std::vector<std::string>& lines) {
  std::string text = "\"";
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i > 0) text += "\\n";
    for (const char c : lines[i]) {
      if (c == '"' || c == '\\') text += '\\';
      text += static_cast<unsigned char>(c) < 0x20 ? ' ' : c;
    }
  }
  return text + "\"";
}

std::string measure_text(SyncTimeMeasure measure) {
  switch (measure) {
    case SyncTimeMeasure::joint1:
      return "the slave's sync time, joint 1 (hip)";
    case SyncTimeMeasure::joint2:
      return "the slave's sync time, joint 2 (knee)";
    default:
      return "the slave's sync time, the later of joints 1 and 2";
  }
}

/// A round tic step (1, 2 or 5 times a power of ten) giving about `tics` tics up to `top` > 0.
double nice_step(double top, double tics) {
  const double raw = top / tics;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * decade >= raw) return m * decade;
  }
  return 10.0 * decade;
}

std::string plural(std::size_t n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

/// What a case (or a heat map cell) shows.
struct Outcome {
  std::optional<double> time;  // s, when synchronized
  bool failed = false;         // failed or invalid
  bool never = false;          // ran, but never synchronized
};

Outcome outcome_of(const CaseResult& r, SyncTimeMeasure measure) {
  Outcome o;
  if (r.status != CaseStatus::ok) {
    o.failed = true;
  } else {
    o.time = sync_time_of(r, measure);
    o.never = !o.time;
  }
  return o;
}

/// Whole-figure font size and the script's common head.
std::string sweep_script_head(const FigureOptions& options, const std::filesystem::path& drawn, int& font) {
  const double scale = std::min(options.width / 1600.0, options.height / 1000.0);
  font = std::max(8, static_cast<int>(std::lround(15.0 * scale)));
  return plot_detail::script_head(options.width, options.height, font, drawn);
}

std::string tics(const char* axis, const std::vector<double>& values) {
  const std::size_t step = (values.size() + kMaxTicLabels - 1) / kMaxTicLabels;
  std::string text = std::string("set ") + axis + "tics (";
  for (std::size_t i = 0; i < values.size(); i += step) {
    if (i > 0) text += ", ";
    text += gnuplot_string(rounded(values[i])) + " " + std::to_string(i);
  }
  return text + ") out nomirror\n";
}

void draw_heat_map(const SweepSpec& spec, std::span<const CaseResult> results,
                   const std::filesystem::path& png, const FigureOptions& options) {
  const SweepParameter& px = spec.parameters[0];
  const SweepParameter& py = spec.parameters[1];
  const std::size_t nx = px.values.size(), ny = py.values.size();
  const std::size_t per_cell = results.size() / (nx * ny);  // the cases of the other parameters
  std::vector<Outcome> cells(nx * ny);
  std::size_t never = 0, failed = 0;
  for (const CaseResult& r : results) {
    // index = (ix ny + iy) per_cell + rest: the first parameter varies slowest.
    const std::size_t ix = r.index / (ny * per_cell), iy = (r.index / per_cell) % ny;
    const Outcome o = outcome_of(r, spec.figure_sync_time);
    never += o.never ? 1 : 0;
    failed += o.failed ? 1 : 0;
    Outcome& cell = cells[ix * ny + iy];
    const bool first = r.index % per_cell == 0;
    if (first) {
      cell = o;
    } else if (!cell.failed) {
      if (o.failed) {
        cell = o;
      } else if (!cell.never) {
        if (o.never) {
          cell = o;
        } else {
          cell.time = std::max(*cell.time, *o.time);
        }
      }
    }
  }
  double low = 0.0, high = 0.0;
  bool any = false;
  for (const Outcome& c : cells) {
    if (!c.time) continue;
    low = any ? std::min(low, *c.time) : *c.time;
    high = any ? std::max(high, *c.time) : *c.time;
    any = true;
  }
  if (!any) low = 0.0, high = 1.0;
  if (high - low < 1e-9 * std::max(1.0, std::abs(high))) {
    const double pad = std::max(1e-3, 0.05 * std::abs(high));
    low -= pad;
    high += pad;
  }

  const bool labelled = nx <= kMaxLabelledColumns && ny <= kMaxLabelledRows;
  std::string synced, dark_labels, light_labels, never_cells, failed_cells;
  for (std::size_t ix = 0; ix < nx; ++ix) {
    for (std::size_t iy = 0; iy < ny; ++iy) {
      const Outcome& c = cells[ix * ny + iy];
      const std::string at = std::to_string(ix) + " " + std::to_string(iy);
      if (c.failed) {
        failed_cells += at + "\n";
      } else if (c.never) {
        never_cells += at + "\n";
      } else {
        synced += at + " " + number(*c.time) + "\n";
        // Light text on the dark (low) end of viridis, dark text on the light end.
        (((*c.time - low) / (high - low)) < 0.6 ? light_labels : dark_labels) +=
            at + " \"" + rounded(*c.time, 3) + "\"\n";
      }
    }
  }

  std::vector<std::string> title = {spec.name + ": " + measure_text(spec.figure_sync_time) + " [s]",
                                    plural(results.size(), "case", "cases") + " (" + std::to_string(nx) +
                                        " x " + std::to_string(ny) + " grid); " +
                                        plural(never, "case", "cases") + " never synchronized (×), " +
                                        std::to_string(failed) + " failed or invalid (!)"};
  if (per_cell > 1) {
    std::string others;
    for (std::size_t j = 2; j < spec.parameters.size(); ++j) {
      others += (others.empty() ? "" : ", ") + spec.parameters[j].key;
    }
    title.push_back("each cell: the worst of its " + std::to_string(per_cell) + " cases over " + others +
                    " (failed, then never, then the latest)");
  }

  const plot_detail::TemporaryDirectory work;
  plot_detail::PendingFigures pending;
  const std::filesystem::path drawn = pending.add(png);
  int font = 0;
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << sweep_script_head(options, drawn, font) << "set title " << lines_string(title) << " noenhanced\n"
    << "set xlabel " << gnuplot_string(px.key) << " noenhanced\n"
    << "set ylabel " << gnuplot_string(py.key) << " noenhanced\n"
    << "set xrange [-0.5:" << number(static_cast<double>(nx) - 0.5) << "]\n"
    << "set yrange [-0.5:" << number(static_cast<double>(ny) - 0.5) << "]\n"
    << tics("x", px.values) << tics("y", py.values) << kPalette << "set cbrange [" << number(low) << ":"
    << number(high)
    << "]\n"
    // A log colour scale when the times span more than a decade, so one slow case does not
    // paint all the others alike.
    << (low > 0.0 && high / low > 10.0 ? "set logscale cb\n" : "") << "set cblabel 'sync time [s]'\n"
    << "set style fill solid 1.0 border lc rgb '#ffffff'\n"
    << "set key outside bottom center horizontal reverse Left samplen 1.5\n"
    << "set lmargin 14\n";
  const int cell_font = std::max(7, font - static_cast<int>(std::max(nx, ny) / 4));
  std::vector<std::string> plots;
  if (!synced.empty()) {
    plots.push_back(work.data_file("synced.dat", synced) +
                    " using 1:2:(0.5):(0.5):3 with boxxyerror fc palette notitle");
  }
  if (!never_cells.empty()) {
    const std::string file = work.data_file("never.dat", never_cells);
    plots.push_back(file + " using 1:2:(0.5):(0.5) with boxxyerror fc rgb '" + kNeverColour +
                    "' title 'never synchronized (×)'");
    plots.push_back(file + " using 1:2:('×') with labels font '," + std::to_string(cell_font + 6) +
                    "' tc rgb '" + kNeverMarkColour + "' notitle");
  }
  if (!failed_cells.empty()) {
    const std::string file = work.data_file("failed.dat", failed_cells);
    plots.push_back(file + " using 1:2:(0.5):(0.5) with boxxyerror fc rgb '" + kFailedColour +
                    "' title 'failed or invalid (!)'");
    plots.push_back(file + " using 1:2:('!') with labels font '," + std::to_string(cell_font + 6) +
                    "' tc rgb '#ffffff' notitle");
  }
  if (labelled && !light_labels.empty()) {
    plots.push_back(work.data_file("light.dat", light_labels) + " using 1:2:3 with labels font '," +
                    std::to_string(cell_font) + "' tc rgb '#ffffff' notitle");
  }
  if (labelled && !dark_labels.empty()) {
    plots.push_back(work.data_file("dark.dat", dark_labels) + " using 1:2:3 with labels font '," +
                    std::to_string(cell_font) + "' tc rgb '#000000' notitle");
  }
  s << "plot ";
  for (std::size_t i = 0; i < plots.size(); ++i) s << (i ? ", \\\n     " : "") << plots[i];
  s << "\n";
  plot_detail::draw(options, s.str(), png.filename().string(), drawn, work.path());
  (void)pending.commit_all();
}

void draw_histogram(const SweepSpec& spec, std::span<const CaseResult> results,
                    const std::filesystem::path& png, const FigureOptions& options) {
  const SweepParameter& px = spec.parameters[0];
  std::vector<double> times;
  std::string points, never_points, failed_points;
  std::size_t never = 0, failed = 0;
  for (const CaseResult& r : results) {
    const Outcome o = outcome_of(r, spec.figure_sync_time);
    const std::string x = number(r.values[0]);
    if (o.time) {
      times.push_back(*o.time);
      points += x + " " + number(*o.time) + "\n";
    } else if (o.never) {
      ++never;
      never_points += x + "\n";
    } else {
      ++failed;
      failed_points += x + "\n";
    }
  }
  double low = 0.0, high = 1.0;
  if (!times.empty()) {
    low = *std::min_element(times.begin(), times.end());
    high = *std::max_element(times.begin(), times.end());
  }
  if (high - low < 1e-9 * std::max(1.0, std::abs(high))) {
    const double pad = std::max(1e-3, 0.05 * std::abs(high));
    low -= pad;
    high += pad;
  }
  // About 2 sqrt(n) bins, 10 to 50: fine enough to show a cluster's spread at a few dozen cases.
  const std::size_t bins = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::ceil(2.0 * std::sqrt(static_cast<double>(times.size())))), 10, 50);
  const double width = (high - low) / static_cast<double>(bins);
  std::vector<std::size_t> counts(bins, 0);
  for (const double t : times) {
    ++counts[std::min(bins - 1, static_cast<std::size_t>((t - low) / width))];
  }
  std::string histogram;
  std::size_t most = 1;
  for (std::size_t b = 0; b < bins; ++b) {
    most = std::max(most, counts[b]);
    histogram +=
        number(low + (static_cast<double>(b) + 0.5) * width) + " " + std::to_string(counts[b]) + "\n";
  }

  const std::string design = spec.design == SweepDesign::latin_hypercube
                                 ? "latin hypercube of " + std::to_string(results.size()) +
                                       " samples, seed " + std::to_string(spec.seed)
                                 : "grid of " + std::to_string(results.size()) + " values of " + px.key;
  const std::vector<std::string> title = {
      spec.name + ": " + measure_text(spec.figure_sync_time) + " (" + design + ")",
      plural(never, "case", "cases") + " of " + std::to_string(results.size()) + " never synchronized, " +
          std::to_string(failed) + " failed or invalid"};

  const plot_detail::TemporaryDirectory work;
  plot_detail::PendingFigures pending;
  const std::filesystem::path drawn = pending.add(png);
  int font = 0;
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << sweep_script_head(options, drawn, font) << "set multiplot layout 1,2 title " << lines_string(title)
    << " noenhanced font '," << font + 1 << "'\n"
    << "set grid lc rgb '#d8d8d8'\n";
  // (a) the histogram.
  s << "set title "
    << gnuplot_string("(a) " + plural(times.size(), "synchronized case", "synchronized cases"))
    << " noenhanced\n"
    << "set xlabel 'sync time [s]'\nset ylabel 'cases'\n"
    << "set xrange [" << number(low - width) << ":" << number(high + width) << "]\n"
    << "set yrange [0:" << number(static_cast<double>(most) * 1.15 + 0.5) << "]\n"
    << "set ytics " << number(std::max(1.0, nice_step(static_cast<double>(most), 5.0))) << "\n"
    << "set boxwidth " << number(width * 0.9) << " absolute\n"
    << "set style fill solid 0.75 border lc rgb '" << kBarColour << "'\n"
    << "unset key\n";
  if (times.empty()) s << "set label 1 'no case synchronized' at graph 0.5, graph 0.5 center\n";
  s << "plot " << work.data_file("histogram.dat", histogram) << " using 1:2 with boxes lc rgb '" << kBarColour
    << "' notitle\n";
  s << "unset label 1\n";
  // (b) the sync time against the first parameter, those without one in a band above.
  double x_low = results.front().values[0], x_high = x_low;
  for (const CaseResult& r : results) {
    x_low = std::min(x_low, r.values[0]);
    x_high = std::max(x_high, r.values[0]);
  }
  // A log axis for a parameter spread in equal ratios.
  const bool log_x = px.spacing == Spacing::logarithmic && x_low > 0.0;
  const double x_pad = x_high > x_low ? 0.04 * (x_high - x_low) : std::max(1e-3, 0.05 * std::abs(x_low));
  // Tics up to the latest sync time, the band one step above them, a dashed line between.
  const double step = nice_step(times.empty() ? 1.0 : std::max(high, 1e-3), 6.0);
  const double top = times.empty() ? 1.0 : std::ceil(high / step) * step;
  const double band = top + step;
  std::string band_text;
  if (never > 0) band_text = "× never synchronized";
  if (failed > 0) band_text += (band_text.empty() ? "" : ", ") + std::string("○ failed");
  s << "set title "
    << gnuplot_string("(b) against " + px.key + (band_text.empty() ? "" : " (top: " + band_text + ")"))
    << " noenhanced\n"
    << "set xlabel " << gnuplot_string(px.key) << " noenhanced\n"
    << "set ylabel 'sync time [s]'\n"
    << (log_x ? "set logscale x\n" : "") << "set xrange [" << number(log_x ? x_low / 1.15 : x_low - x_pad)
    << ":" << number(log_x ? x_high * 1.15 : x_high + x_pad) << "]\n"
    << "set yrange [0:" << number(band + 0.6 * step) << "]\n"
    << "set ytics 0, " << number(step) << ", " << number(top) << "\n"
    << "set arrow 1 from graph 0, first " << number(top + step / 2) << " to graph 1, first "
    << number(top + step / 2) << " nohead dt 2 lc rgb '#a0a0a0'\n"
    << "set ytics add ('never' " << number(band) << ")\n"
    << "unset key\n";
  std::vector<std::string> plots;
  const std::string style = spec.design == SweepDesign::grid ? "linespoints" : "points";
  if (!points.empty()) {
    plots.push_back(work.data_file("points.dat", points) + " using 1:2 with " + style +
                    " pt 7 ps 1.2 lc rgb '" + kPointColour + "' title 'synchronized'");
  }
  if (!never_points.empty()) {
    plots.push_back(work.data_file("never.dat", never_points) + " using 1:(" + number(band) +
                    ") with points pt 2 ps 2 lw 2 lc rgb '" + kNeverMarkColour + "' title " +
                    gnuplot_string("never synchronized (" + std::to_string(never) + ")"));
  }
  if (!failed_points.empty()) {
    plots.push_back(work.data_file("failed.dat", failed_points) + " using 1:(" + number(band) +
                    ") with points pt 6 ps 2 lw 2 lc rgb '" + kFailedColour + "' title " +
                    gnuplot_string("failed or invalid (" + std::to_string(failed) + ")"));
  }
  s << "plot ";
  for (std::size_t i = 0; i < plots.size(); ++i) s << (i ? ", \\\n     " : "") << plots[i];
  s << "\nunset multiplot\n";
  plot_detail::draw(options, s.str(), png.filename().string(), drawn, work.path());
  (void)pending.commit_all();
}

}  // namespace

std::filesystem::path write_sweep_figure(const SweepSpec& spec, std::span<const CaseResult> results,
                                         const std::filesystem::path& directory,
                                         const FigureOptions& options) {
  if (options.width < 100 || options.height < 100 || options.width > 20000 || options.height > 20000) {
    throw FigureError("figure size " + std::to_string(options.width) + "x" + std::to_string(options.height) +
                      " px: expected 100 to 20000 px each way");
  }
  if (spec.parameters.empty() || results.empty()) throw FigureError("a sweep figure needs cases");
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (results[i].index != i || results[i].values.size() != spec.parameters.size()) {
      throw FigureError("a sweep figure needs every case's result in case order (case " + std::to_string(i) +
                        " is missing or does not fit the spec)");
    }
  }
  const bool heat_map = spec.design == SweepDesign::grid && spec.parameters.size() >= 2;
  if (heat_map) {
    std::size_t cells = spec.parameters[0].values.size() * spec.parameters[1].values.size();
    if (results.size() % cells != 0) throw FigureError("the results do not fill the spec's grid");
  }
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) {
    throw FigureError("cannot create the figure directory " + directory.string() + ": " + error.message());
  }
  const std::filesystem::path png = directory / (heat_map ? kSweepHeatMapFile : kSweepHistogramFile);
  if (heat_map) {
    draw_heat_map(spec, results, png, options);
  } else {
    draw_histogram(spec, results, png, options);
  }
  return png;
}

}  // namespace legsync
