#include "legsync/plot/figures.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <locale>
#include <optional>
#include <span>
#include <sstream>
#include <string_view>
#include <tuple>
#include <utility>

#include "gnuplot.hpp"
#include "legsync/io/atomic_file.hpp"
#include "legsync/metrics/sync_metrics.hpp"
#include "legsync/model/kinematics.hpp"

namespace legsync {
namespace {

// Running gnuplot (gnuplot.hpp, shared with the jitter histogram).
using plot_detail::draw;
using plot_detail::gnuplot_path;
using plot_detail::gnuplot_string;
using plot_detail::kGnuplotMissingHint;
using plot_detail::number;
using plot_detail::PendingFigures;
using plot_detail::ProcessOutcome;
using plot_detail::run_program;
using plot_detail::TemporaryDirectory;
using plot_detail::write_text_file;

// A 1600 px wide panel shows no more than that many distinct x positions; 20000 points per
// curve keeps the chattering visible while a long or finely sampled run stays small.
constexpr std::size_t kMaxPointsPerCurve = 20000;
// The zooms keep every row of a finer run (2 s at 0.1 ms) so the chattering is not aliased.
constexpr std::size_t kMaxPointsPerZoomCurve = 40000;
// The paper's zooms (figures 4 and 5): q1 over the first 0.6 s, q2 and the torques over 2 s.
constexpr double kJointOneZoom = 0.6;
constexpr double kJointTwoZoom = 2.0;
constexpr double kTorqueZoom = 2.0;
constexpr int kIntermediatePostures = 6;
// The width of one graph of the 2x2 figures (4 and 5), a fraction of the figure's width: the
// multiplot margins 0.07 and 0.98 less the spacing 0.08, halved.
constexpr double kPanelWidth = (0.98 - 0.07 - 0.08) / 2.0;
// Figure 3's key in two columns: about this many characters wide, each about this many font
// sizes (pt, at the terminal's 72 dpi: pixels) wide, as gnuplot lays them out.
constexpr double kKeyCharacters = 66.0;
constexpr double kCharacterWidth = 0.7;
// Panel (d) of figure 5 shows the errors within this many tolerances of zero.
constexpr double kToleranceZoomFactor = 2.5;

// One colour per leg (master blue, slave red), a lighter shade for joint 2; the desired path
// and references are black or green and dashed.
constexpr const char* kMasterColour = "#1f5fbf";
constexpr const char* kMasterLightColour = "#5ab4ef";
constexpr const char* kMasterPastelColour = "#b5d3f2";
constexpr const char* kSlaveColour = "#d0202a";
constexpr const char* kSlaveLightColour = "#f28e2b";
constexpr const char* kSlavePastelColour = "#f5b8b0";
constexpr const char* kDesiredColour = "#000000";
constexpr const char* kReferenceColour = "#000000";
constexpr const char* kIdleColour = "#9a9a9a";

/// A number for a label, rounded to `digits` significant digits.
std::string rounded(double value, int digits = 3) {
  if (!std::isfinite(value)) return "?";
  std::array<char, 32> buffer{};
  std::snprintf(buffer.data(), buffer.size(), "%.*g", digits, value);
  return buffer.data();
}

/// Whitespace-separated columns, one line per row; blocks separated by blank lines.
class DataText {
 public:
  void row(std::initializer_list<double> values) {
    bool first = true;
    for (const double value : values) {
      if (!first) text_ += ' ';
      text_ += number(value);
      first = false;
    }
    text_ += '\n';
  }
  /// Numbers and a text column (gnuplot's `with labels`).
  void labelled_row(std::initializer_list<double> values, std::string_view label) {
    for (const double value : values) text_ += number(value) + ' ';
    text_ += '"';
    for (const char c : label) text_ += c == '"' ? '\'' : c;
    text_ += "\"\n";
  }
  /// One blank line: a break in a line plot.
  void break_line() { text_ += '\n'; }
  /// Two blank lines: the start of the next data set (gnuplot's `index`).
  void next_index() { text_ += "\n\n"; }
  [[nodiscard]] const std::string& text() const noexcept { return text_; }

 private:
  std::string text_;
};

/// The rows with t <= t_end, at most about max_points of them evenly strided, the last one
/// always kept so a curve ends where the data end.
std::vector<std::size_t> plotted_rows(std::span<const OutputRow> rows, double t_end, std::size_t max_points) {
  const auto end = std::upper_bound(rows.begin(), rows.end(), t_end,
                                    [](double t, const OutputRow& row) { return t < row.t; });
  const auto count = static_cast<std::size_t>(end - rows.begin());
  std::vector<std::size_t> indices;
  if (count == 0) return indices;
  const std::size_t stride = (count + max_points - 1) / max_points;
  for (std::size_t i = 0; i < count; i += stride) indices.push_back(i);
  if (indices.back() != count - 1) indices.push_back(count - 1);
  return indices;
}

/// Hip, knee and foot of posture q.
std::array<Vector2, 3> leg_points(const LegModel& leg, const Vector2& q) {
  const Vector2 knee(leg.l1() * std::cos(q[0]), leg.l1() * std::sin(q[0]));
  return {Vector2::Zero(), knee, forward_kinematics(leg, q)};
}

/// The figure's size relative to the default 1600x1000 px.
double size_scale(const FigureOptions& options) {
  return std::min(options.width / 1600.0, options.height / 1000.0);
}

/// The text size, pt: 14 at the default size, in proportion otherwise (8 at least).
int font_size(const FigureOptions& options) {
  return std::max(8, static_cast<int>(std::lround(14.0 * size_scale(options))));
}

/// The common part of every script: terminal, output, fonts, missing-data marker.
std::ostringstream script_header(const FigureOptions& options, const std::filesystem::path& png) {
  std::ostringstream script;
  script.imbue(std::locale::classic());  // no digit grouping in sizes
  // Line widths and point sizes in the scripts are for the default size.
  const double line_scale = std::clamp(size_scale(options), 0.5, 3.0);
  script << plot_detail::script_head(options.width, options.height, font_size(options), png, line_scale)
         << "set pointsize " << number(line_scale) << "\n"
         << "set grid lc rgb '#d8d8d8'\n"
         << "set border lw 1.2\n"
         // Keys just above the graphs, under their titles: inside they would hide curves that
         // fill the whole panel.
         << "set key at graph 0.5, graph 1.02 center bottom horizontal Left reverse box"
         << " samplen 2.5 height 0.5\n";
  return script;
}

/// `set multiplot` with a page title naming the scenario (noenhanced: the name is the user's)
/// and fixed margins (screen fractions), so every graph has the same size and the room above
/// (and for figure 3 below) it that its title and key need.
std::string multiplot(int panel_rows, int panel_columns, std::string_view figure, const Scenario& scenario,
                      const FigureOptions& options, double top = 0.86, double vertical_gap = 0.17) {
  constexpr double kBottom = 0.07;
  return "set multiplot layout " + std::to_string(panel_rows) + "," + std::to_string(panel_columns) +
         " title " + gnuplot_string(std::string(figure) + " — scenario \"" + scenario.name + "\"") +
         " font '," + std::to_string(font_size(options) + 4) + "' noenhanced margins 0.07,0.98," +
         number(kBottom) + "," + number(top) + " spacing 0.08," + number(vertical_gap) + "\n";
}

/// How many rows a horizontal key of these entries takes above a graph of a 2x2 multiplot:
/// gnuplot gives every entry the width of the widest, about 0.85 font sizes per character
/// plus the sample.
int key_rows_above(std::initializer_list<std::string_view> titles, const FigureOptions& options) {
  std::size_t widest = 0;
  for (const std::string_view title : titles) {
    // Enhanced-text markup and UTF-8 continuation bytes take no room.
    const auto visible = std::count_if(title.begin(), title.end(), [](char c) {
      return c != '_' && c != '{' && c != '}' && (static_cast<unsigned char>(c) & 0xC0) != 0x80;
    });
    widest = std::max(widest, static_cast<std::size_t>(visible));
  }
  const double entry_width = (static_cast<double>(widest) + 5.5) * 0.85 * font_size(options);
  const double graph_width = kPanelWidth * options.width;
  const auto per_row = std::max<std::size_t>(1, static_cast<std::size_t>(graph_width / entry_width));
  return static_cast<int>((titles.size() + per_row - 1) / per_row);
}

/// Lifts the panel titles above a key of `key_rows` rows just above the graph.
std::string title_above_key(int key_rows) {
  return "set title offset 0," + number(0.5 + 1.2 * key_rows) + "\n";
}

// ---------------------------------------------------------------------------------------
// Figure 3: both legs with the path and postures.

struct LegPanel {
  std::string title;
  std::string leg_symbol;  // "m" or "s": subscripts in the key
  const LegModel* leg;
  const char* colour;
  const char* pastel;
  Vector2 idle_q;
  Vector2 start_q;
  std::string start_label;
  std::string desired_label;
  std::filesystem::path data;
};

/// The rows of the intermediate postures, evenly spread between the first and the last.
std::array<std::size_t, kIntermediatePostures> intermediate_rows(std::span<const OutputRow> rows) {
  std::array<std::size_t, kIntermediatePostures> indices{};
  const std::size_t last = rows.size() - 1;
  for (std::size_t k = 0; k < indices.size(); ++k) {
    indices[k] = last * (k + 1) / (indices.size() + 1);
  }
  return indices;
}

/// Writes the panel's data sets: 0 the desired path, 1 the foot trace, 2 the idle posture,
/// 3 the start posture, 4 the intermediate postures, 5 the final posture, 6 the times of the
/// intermediate postures (x, y, text) beside their feet. Extends the bounding box
/// [box_min, box_max] with every point.
void write_leg_data(const LegPanel& panel, std::span<const OutputRow> rows, bool is_master,
                    const Vector2& path_center, Vector2& box_min, Vector2& box_max) {
  DataText data;
  const auto include = [&](const Vector2& p) {
    if (!p.allFinite()) return;
    box_min = box_min.cwiseMin(p);
    box_max = box_max.cwiseMax(p);
  };
  const std::vector<std::size_t> indices = plotted_rows(rows, rows.back().t, kMaxPointsPerCurve);
  for (const std::size_t i : indices) {
    data.row({rows[i].foot_d[0], rows[i].foot_d[1]});
    include(rows[i].foot_d);
  }
  data.next_index();
  for (const std::size_t i : indices) {
    const Vector2& foot = is_master ? rows[i].foot_m : rows[i].foot_s;
    data.row({foot[0], foot[1]});
    include(foot);
  }
  const auto joints = [&](std::size_t i) { return is_master ? rows[i].qm : rows[i].qs; };
  const auto posture = [&](const Vector2& q) {
    for (const Vector2& p : leg_points(*panel.leg, q)) {
      data.row({p[0], p[1]});
      include(p);
    }
  };
  data.next_index();
  posture(panel.idle_q);
  data.next_index();
  posture(panel.start_q);
  data.next_index();
  for (const std::size_t i : intermediate_rows(rows)) {
    posture(joints(i));
    data.break_line();
  }
  data.next_index();
  posture(joints(rows.size() - 1));
  data.next_index();
  // Each time label sits just outside the path, away from the legs inside it.
  const double label_distance = 0.035 * std::max(panel.leg->l1() + panel.leg->l2(), 1e-3);
  std::vector<Vector2> labelled_feet;
  for (const std::size_t i : intermediate_rows(rows)) {
    const Vector2 foot = forward_kinematics(*panel.leg, joints(i));
    // A leg at rest (the slave before an anti-phase delay) keeps the first time only.
    if (std::any_of(labelled_feet.begin(), labelled_feet.end(),
                    [&](const Vector2& other) { return (other - foot).norm() < label_distance; })) {
      continue;
    }
    labelled_feet.push_back(foot);
    const Vector2 outward = foot - path_center;
    const double norm = outward.norm();
    const Vector2 at = norm > 0.0 ? Vector2(foot + label_distance * outward / norm) : foot;
    data.labelled_row({at[0], at[1]}, rounded(rows[i].t, 2) + " s");
    include(at);
  }
  write_text_file(panel.data, data.text());
}

std::string figure3_script(const Scenario& scenario, const SimulationResult& result,
                           const FigureOptions& options, const std::filesystem::path& png,
                           const std::filesystem::path& work) {
  const OutputRows& rows = result.rows;
  std::array<LegPanel, 2> panels = {
      LegPanel{"Master leg (natural)", "m", &scenario.master.leg, kMasterColour, kMasterPastelColour,
               rows.front().qm, rows.front().qd, "path start q_d(0)", "desired foot path x_d",
               work / "figure3_master.dat"},
      LegPanel{"Slave leg (prosthesis)", "s", &scenario.slave.leg, kSlaveColour, kSlavePastelColour,
               scenario.slave.initial_q, rows.front().qrs, "reference start q_{rs}(0)",
               "desired path x_d (master's)", work / "figure3_slave.dat"}};
  Vector2 box_min = Vector2::Zero();  // the hip is always shown
  Vector2 box_max = Vector2::Zero();
  // Labels are pushed away from the path's centre: the circle's, or a recorded foot path's mean.
  Vector2 path_center = Vector2::Zero();
  if (const CirclePath* circle = circle_path(scenario)) {
    path_center = circle->center;
  } else {
    for (const OutputRow& row : rows) path_center += row.foot_d / static_cast<double>(rows.size());
  }
  write_leg_data(panels[0], rows, true, path_center, box_min, box_max);
  write_leg_data(panels[1], rows, false, path_center, box_min, box_max);
  const Vector2 margin = 0.06 * (box_max - box_min).cwiseMax(Vector2(0.1, 0.1));
  box_min -= margin;
  box_max += margin;

  // Both graphs placed explicitly (screen fractions) with the same ranges and a height in
  // proportion to the width in pixels: one metre is as long along x as along y, and the
  // same in both panels.
  constexpr double kTop = 0.87;  // below the page title and the panel titles
  constexpr double kGap = 0.07;
  const double pixel_ratio = static_cast<double>(options.width) / options.height;
  double panel_width = (0.99 - 0.06 - kGap) / 2.0;
  // The key below the graph needs the tic labels, the x label and its rows: one column of
  // six entries where the height allows, else two columns where they fit the width.
  const double line_height = 1.5 * font_size(options) / options.height;  // screen fraction
  const double x_label_height = 3.5 * line_height;
  const auto room_below = [&](int key_rows) { return x_label_height + (1.5 + key_rows) * line_height; };
  const Vector2 extent = box_max - box_min;
  const double aspect = extent[1] / extent[0];
  double graph_height = panel_width * pixel_ratio * aspect;
  const bool two_columns_fit =
      kKeyCharacters * kCharacterWidth * font_size(options) <= panel_width * options.width;
  const int key_rows = graph_height <= kTop - room_below(6) || !two_columns_fit ? 6 : 3;
  if (graph_height > kTop - room_below(key_rows)) {
    graph_height = kTop - room_below(key_rows);
    panel_width = graph_height / (pixel_ratio * aspect);
  }
  const double top = kTop;
  const double bottom = top - graph_height;
  const double first_left = 0.525 - panel_width - 0.5 * kGap;

  std::ostringstream script = script_header(options, png);
  script << "set multiplot title "
         << gnuplot_string("Figure 3: legs and desired foot path — scenario \"" + scenario.name + "\"")
         << " font '," << font_size(options) + 4 << "' noenhanced\n"
         << "set xlabel 'x [m]'\nset ylabel 'y [m]'\n"
         << "set xrange [" << number(box_min[0]) << ":" << number(box_max[0]) << "]\n"
         << "set yrange [" << number(box_min[1]) << ":" << number(box_max[1]) << "]\n"
         << "set tmargin at screen " << number(top) << "\n"
         << "set bmargin at screen " << number(bottom) << "\n"
         << "set title offset 0,0\n"
         << "set label 1 'hip' at first 0, first 0 offset 1.2,0.6 front\n";
  double left = first_left;
  for (const LegPanel& panel : panels) {
    const std::string d = gnuplot_path(panel.data);
    const std::string sym = panel.leg_symbol;
    script << "set lmargin at screen " << number(left) << "\n"
           << "set rmargin at screen " << number(left + panel_width) << "\n"
           << "set key at screen " << number(left + 0.5 * panel_width) << ", screen "
           << number(bottom - x_label_height) << " center top vertical maxrows " << key_rows
           << " samplen 2 width -7\n";
    left += panel_width + kGap;
    script << "set title "
           << gnuplot_string(panel.title + ": l_1 = " + rounded(panel.leg->l1()) +
                             " m, l_2 = " + rounded(panel.leg->l2()) + " m")
           << "\n"
           << "plot " << d << " index 0 with lines dt 2 lw 2 lc rgb '" << kDesiredColour << "' title "
           << gnuplot_string(panel.desired_label) << ", \\\n"
           << "  " << d << " index 1 with lines lw 1.5 lc rgb '" << panel.colour << "' title 'foot trace x_"
           << sym << "', \\\n"
           << "  " << d << " index 2 with linespoints lw 4 pt 7 ps 1.4 lc rgb '" << kIdleColour
           << "' title 'idle posture q_" << sym << "(0)', \\\n"
           << "  " << d << " index 3 with linespoints dt 3 lw 3 pt 6 ps 1.6 lc rgb '#303030'"
           << " title " << gnuplot_string(panel.start_label) << ", \\\n"
           << "  " << d << " index 4 with linespoints lw 2.5 pt 7 ps 1 lc rgb '" << panel.pastel
           << "' title 'postures at the times marked', \\\n"
           << "  " << d << " index 5 with linespoints lw 5 pt 7 ps 1.6 lc rgb '#000000'"
           << " title 'final posture (t = " << rounded(rows.back().t) << " s)', \\\n"
           << "  " << d << " index 6 using 1:2:3 with labels center font '," << font_size(options) - 3
           << "' tc rgb '#505050' notitle, \\\n"
           << "  '+' using (0):(0) every ::0::0 with points pt 5 ps 2.2 lc rgb '#000000'"
           << " notitle\n";
  }
  script << "unset multiplot\n";
  return script.str();
}

// ---------------------------------------------------------------------------------------
// Figure 4: joint positions against time.

std::string figure4_script(const Scenario& scenario, const SimulationResult& result,
                           const FigureOptions& options, const std::filesystem::path& png,
                           const std::filesystem::path& work) {
  const OutputRows& rows = result.rows;
  const double t_end = rows.back().t;
  const double zoom_end = std::min(std::max(kJointOneZoom, kJointTwoZoom), t_end);
  const std::filesystem::path whole = work / "figure4_whole.dat";
  const std::filesystem::path zoom = work / "figure4_zoom.dat";
  // Columns: 1 t, 2-3 qd, 4-5 qm, 6-7 qs, 8-9 qrs.
  for (const auto& [path, end, max_points] :
       {std::tuple{whole, t_end, kMaxPointsPerCurve}, std::tuple{zoom, zoom_end, kMaxPointsPerZoomCurve}}) {
    DataText data;
    for (const std::size_t i : plotted_rows(rows, end, max_points)) {
      const OutputRow& r = rows[i];
      data.row({r.t, r.qd[0], r.qd[1], r.qm[0], r.qm[1], r.qs[0], r.qs[1], r.qrs[0], r.qrs[1]});
    }
    write_text_file(path, data.text());
  }
  // In phase the slave's reference is q_m itself: a fourth curve would only hide it.
  const bool show_reference = scenario.sync.mode == SyncMode::anti_phase;

  std::ostringstream script = script_header(options, png);
  // The widest titles of the key below, to know how many rows it takes.
  const int key_rows =
      show_reference
          ? key_rows_above({"slave q_{s1}", "master q_{m1}", "reference q_{rs1}", "desired q_{d1}"}, options)
          : key_rows_above({"slave q_{s1}", "master q_{m1}", "desired q_{d1}"}, options);
  const double extra_rows = static_cast<double>(key_rows - 1);
  script << multiplot(2, 2, "Figure 4: joint positions", scenario, options, 0.86 - 0.025 * extra_rows,
                      0.17 + 0.03 * extra_rows)
         << title_above_key(key_rows) << "set xlabel 't [s]'\n";
  struct Panel {
    std::string title;
    int joint;  // 0 or 1
    double end;
    const std::filesystem::path* data;
  };
  const std::array<Panel, 4> panels = {
      Panel{"(a) q_1, whole run", 0, t_end, &whole}, Panel{"(b) q_2, whole run", 1, t_end, &whole},
      Panel{"(c) q_1, zoom on t ≤ " + rounded(std::min(kJointOneZoom, t_end)) + " s", 0,
            std::min(kJointOneZoom, t_end), &zoom},
      Panel{"(d) q_2, zoom on t ≤ " + rounded(std::min(kJointTwoZoom, t_end)) + " s", 1,
            std::min(kJointTwoZoom, t_end), &zoom}};
  for (const Panel& panel : panels) {
    const std::string d = gnuplot_path(*panel.data);
    const std::string j = std::to_string(panel.joint + 1);
    const int column = 2 + panel.joint;  // qd of this joint; qm, qs, qrs every 2 further
    script << "set title " << gnuplot_string(panel.title) << "\n"
           << "set ylabel 'q_" << j << " [rad]'\n"
           << "set xrange [0:" << number(panel.end) << "]\n"
           << "plot " << d << " using 1:" << column + 4 << " with lines lw 4 lc rgb '" << kSlaveColour
           << "' title 'slave q_{s" << j << "}', \\\n"
           << "  " << d << " using 1:" << column + 2 << " with lines lw 2 lc rgb '" << kMasterColour
           << "' title 'master q_{m" << j << "}', \\\n";
    if (show_reference) {
      script << "  " << d << " using 1:" << column + 6 << " with lines dt 4 lw 2 lc rgb '" << kReferenceColour
             << "' title 'reference q_{rs" << j << "}', \\\n";
    }
    script << "  " << d << " using 1:" << column << " with lines dt 2 lw 2 lc rgb '" << kDesiredColour
           << "' title 'desired q_{d" << j << "}'\n";
  }
  script << "unset multiplot\n";
  return script.str();
}

// ---------------------------------------------------------------------------------------
// Figure 5: torques and synchronization errors.

/// The y range of a torque panel. The saturated first milliseconds reach k_n (over 1000 N m
/// for the paper's slave) and would flatten the rest of the run to a line, so the range
/// covers the bulk of the values and a note lists the peaks left off scale.
struct TorqueRange {
  bool clipped = false;
  double low = 0.0;
  double high = 0.0;
  std::string note;
};

TorqueRange torque_range(std::span<const OutputRow> rows, double end) {
  // The quantile leaves off at most this fraction of the samples at each end.
  constexpr double kOffScaleFraction = 0.005;
  constexpr double kMargin = 0.15;
  std::vector<double> values;
  for (const OutputRow& r : rows) {
    if (r.t > end) break;
    for (const double v : {r.tau_m[0], r.tau_m[1], r.tau_s[0], r.tau_s[1]}) {
      if (std::isfinite(v)) values.push_back(v);
    }
  }
  TorqueRange range;
  if (values.size() < 8) return range;
  const auto quantile = [&](double fraction) {
    const auto k = static_cast<std::size_t>(fraction * static_cast<double>(values.size() - 1));
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    return values[k];
  };
  const double bulk_low = quantile(kOffScaleFraction);
  const double bulk_high = quantile(1.0 - kOffScaleFraction);
  const double span = std::max(bulk_high - bulk_low, 1e-9);
  range.low = bulk_low - kMargin * span;
  range.high = bulk_high + kMargin * span;

  struct Curve {
    const char* name;
    bool slave;
    int joint;
  };
  constexpr std::array<Curve, 4> curves = {Curve{"τ_{s1}", true, 0}, Curve{"τ_{s2}", true, 1},
                                           Curve{"τ_{m1}", false, 0}, Curve{"τ_{m2}", false, 1}};
  std::string peaks;
  for (const Curve& curve : curves) {
    double low = std::numeric_limits<double>::infinity();
    double high = -low;
    for (const OutputRow& r : rows) {
      if (r.t > end) break;
      const double v = curve.slave ? r.tau_s[curve.joint] : r.tau_m[curve.joint];
      if (std::isfinite(v)) {
        low = std::min(low, v);
        high = std::max(high, v);
      }
    }
    if (low < range.low || high > range.high) {
      peaks += std::string(peaks.empty() ? "" : ", ") + curve.name + " " + rounded(low, 4) + " … " +
               rounded(high, 4);
    }
  }
  range.clipped = !peaks.empty();
  range.note = "off scale: " + peaks + " N m";
  return range;
}

std::string sync_time_text(const std::optional<double>& time) {
  if (!time) return "never synchronized";
  if (*time <= 0.0) return "within tolerance from t = 0";
  return "synchronized at " + rounded(*time) + " s";
}

std::string figure5_script(const Scenario& scenario, const SimulationResult& result,
                           const FigureOptions& options, const std::filesystem::path& png,
                           const std::filesystem::path& work) {
  const OutputRows& rows = result.rows;
  const double t_end = rows.back().t;
  const double zoom_end = std::min(kTorqueZoom, t_end);
  const std::filesystem::path whole = work / "figure5_whole.dat";
  const std::filesystem::path zoom = work / "figure5_zoom.dat";
  // Columns: 1 t, 2-3 tau_m, 4-5 tau_s, 6-7 es.
  for (const auto& [path, end, max_points] :
       {std::tuple{whole, t_end, kMaxPointsPerCurve}, std::tuple{zoom, zoom_end, kMaxPointsPerZoomCurve}}) {
    DataText data;
    for (const std::size_t i : plotted_rows(rows, end, max_points)) {
      const OutputRow& r = rows[i];
      data.row({r.t, r.tau_m[0], r.tau_m[1], r.tau_s[0], r.tau_s[1], r.es[0], r.es[1]});
    }
    write_text_file(path, data.text());
  }
  const RunMetrics metrics = compute_metrics(rows, scenario.sync_tolerance);
  const Vector2 tolerance = metrics.sync_tolerance;
  const std::string percent = rounded(100.0 * scenario.sync_tolerance) + " %";

  std::ostringstream script = script_header(options, png);
  const int key_rows = key_rows_above({"τ_{s1}", "τ_{s2}", "τ_{m1}", "τ_{m2}"}, options);
  script << multiplot(2, 2, "Figure 5: torques and synchronization errors", scenario, options,
                      0.86 - 0.025 * static_cast<double>(key_rows - 1))
         << title_above_key(key_rows) << "set xlabel 't [s]'\n"
         << "set style textbox opaque noborder\n";

  const auto torque_panel = [&](const std::string& title, double end, const std::filesystem::path& data) {
    const TorqueRange range = torque_range(rows, end);
    script << "set title " << gnuplot_string(title) << "\n"
           << "set xrange [0:" << number(end) << "]\n";
    if (range.clipped) {
      script << "set yrange [" << number(range.low) << ":" << number(range.high) << "]\n"
             << "set label 10 " << gnuplot_string(range.note)
             << " at graph 0.015, graph 0.04 left front boxed font '," << font_size(options) - 2 << "'\n";
    } else {
      script << "set autoscale y\nunset label 10\n";
    }
    const std::string d = gnuplot_path(data);
    script << "plot " << d << " using 1:4 with lines lw 1.5 lc rgb '" << kSlaveColour
           << "' title 'τ_{s1}', \\\n"
           << "  " << d << " using 1:5 with lines lw 1.5 lc rgb '" << kSlaveLightColour
           << "' title 'τ_{s2}', \\\n"
           << "  " << d << " using 1:2 with lines lw 1.5 lc rgb '" << kMasterColour
           << "' title 'τ_{m1}', \\\n"
           << "  " << d << " using 1:3 with lines lw 1.5 lc rgb '" << kMasterLightColour
           << "' title 'τ_{m2}'\n";
  };
  script << "set ylabel 'τ [N m]'\n";
  torque_panel("(a) joint torques, whole run", t_end, whole);
  torque_panel("(b) joint torques, zoom on t ≤ " + rounded(zoom_end) + " s (chattering)", zoom_end, zoom);
  script << "unset label 10\nset autoscale y\n";

  // Sync instants as vertical markers (none at t = 0: that is the axis itself).
  const std::array<const char*, 2> joint_colours = {kSlaveColour, kSlaveLightColour};
  int arrow = 1;
  for (int joint = 0; joint < 2; ++joint) {
    const std::optional<double>& time = metrics.sync_time[joint];
    if (time && *time > 0.0) {
      script << "set arrow " << arrow++ << " from first " << number(*time) << ", graph 0 to first "
             << number(*time) << ", graph 1 nohead dt 3 lw 2 lc rgb '" << joint_colours[joint] << "' back\n";
    }
  }
  const auto error_plot = [&]() {
    const std::string d = gnuplot_path(whole);
    script << "plot " << d << " using 1:6 with lines lw 2 lc rgb '" << kSlaveColour << "' title "
           << gnuplot_string("e_{s1} (" + sync_time_text(metrics.sync_time[0]) + ")") << ", \\\n"
           << "  " << d << " using 1:7 with lines lw 2 lc rgb '" << kSlaveLightColour << "' title "
           << gnuplot_string("e_{s2} (" + sync_time_text(metrics.sync_time[1]) + ")") << ", \\\n";
    for (int joint = 0; joint < 2; ++joint) {
      const std::string value = number(tolerance[joint]);
      script << "  " << value << " with lines dt 2 lw 1.5 lc rgb '" << joint_colours[joint] << "' title "
             << gnuplot_string("±" + percent + " band, joint " + std::to_string(joint + 1) + " (±" +
                               rounded(tolerance[joint]) + " rad)")
             << ", \\\n"
             << "  -" << value << " with lines dt 2 lw 1.5 lc rgb '" << joint_colours[joint] << "' notitle"
             << (joint == 0 ? ", \\\n" : "\n");
    }
  };
  // One key for (c) and (d), inside (c) on the side away from the initial error, where the
  // settled errors leave room.
  double lowest_error = 0.0;
  double highest_error = 0.0;
  for (const OutputRow& r : rows) {
    lowest_error = std::min({lowest_error, r.es[0], r.es[1]});
    highest_error = std::max({highest_error, r.es[0], r.es[1]});
  }
  script << "set key inside right " << (-lowest_error > highest_error ? "bottom" : "top")
         << " vertical Left reverse opaque box samplen 2.5\n"
         << "set title offset 0,0\n"
         << "set ylabel 'e_s [rad]'\n"
         << "set title '(c) synchronization errors e_s = q_{rs} - q_s, whole run'\n"
         << "set xrange [0:" << number(t_end) << "]\n"
         << "set samples 2\n";  // the tolerance lines are constants
  error_plot();
  const double band = kToleranceZoomFactor * std::max(tolerance[0], tolerance[1]);
  script << "set title " << gnuplot_string("(d) e_{s1}, e_{s2} as in (c), zoom on the ±" + percent + " band")
         << "\n"
         << "unset key\n";
  if (std::isfinite(band) && band > 0.0) {
    script << "set yrange [" << number(-band) << ":" << number(band) << "]\n";
  }
  error_plot();
  script << "unset multiplot\n";
  return script.str();
}

// ---------------------------------------------------------------------------------------
// Gait runs: joints against time and against the gait cycle, the period estimate, errors.

constexpr double kDegrees = 180.0 / 3.14159265358979323846;

/// Joints against time: master, slave, the slave's reference and the person's other leg.
std::string gait_joints_script(const Scenario& scenario, const SimulationResult& result,
                               const FigureOptions& options, const std::filesystem::path& png,
                               const std::filesystem::path& work) {
  const OutputRows& rows = result.rows;
  const std::filesystem::path data_path = work / "gait_joints.dat";
  DataText data;  // 1 t, 2-3 qm, 4-5 qs, 6-7 qrs, 8-9 other leg (degrees)
  for (const std::size_t i : plotted_rows(rows, rows.back().t, kMaxPointsPerCurve)) {
    const OutputRow& r = rows[i];
    const Vector2 other = result.gait[i].other_leg_q;
    data.row({r.t, r.qm[0] * kDegrees, r.qm[1] * kDegrees, r.qs[0] * kDegrees, r.qs[1] * kDegrees,
              r.qrs[0] * kDegrees, r.qrs[1] * kDegrees, other[0] * kDegrees, other[1] * kDegrees});
  }
  write_text_file(data_path, data.text());
  std::ostringstream script = script_header(options, png);
  script << multiplot(2, 1, "Gait: joints against time", scenario, options, 0.86, 0.14) << title_above_key(1)
         << "set xlabel 't [s]'\nset xrange [0:" << number(rows.back().t) << "]\n";
  const std::string d = gnuplot_path(data_path);
  for (int joint = 0; joint < 2; ++joint) {
    const std::string j = std::to_string(joint + 1);
    script << "set title " << gnuplot_string(joint == 0 ? "(a) hip q_1" : "(b) knee q_2") << "\n"
           << "set ylabel 'q_" << j << " [deg]'\n"
           << "plot " << d << " using 1:" << 2 + joint << " with lines lw 2 lc rgb '" << kMasterColour
           << "' title 'master q_{m" << j << "}', \\\n"
           << "  " << d << " using 1:" << 6 + joint << " with lines dt 4 lw 2 lc rgb '" << kReferenceColour
           << "' title 'reference q_{rs" << j << "}', \\\n";
    if (result.has_other_leg) {
      script << "  " << d << " using 1:" << 8 + joint << " with lines lw 3 lc rgb '#000000'"
             << " title 'other leg (recorded)', \\\n";
    }
    script << "  " << d << " using 1:" << 4 + joint << " with lines lw 2 lc rgb '" << kSlaveColour
           << "' title 'slave q_{s" << j << "}'\n";
  }
  script << "unset multiplot\n";
  return script.str();
}

/// Slave and other leg against the gait cycle (the estimator's phase), one line per cycle.
std::string gait_cycle_script(const Scenario& scenario, const SimulationResult& result,
                              const FigureOptions& options, const std::filesystem::path& png,
                              const std::filesystem::path& work) {
  const OutputRows& rows = result.rows;
  const std::filesystem::path data_path = work / "gait_cycle.dat";
  DataText data;  // 1 cycle %, 2-3 qs, 4-5 other leg, 6-7 qrs (degrees); a break at each wrap
  double previous_phase = -1.0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const GaitRow& g = result.gait[i];
    if (!g.period_trusted) continue;
    if (g.cycle_phase < previous_phase) data.break_line();
    previous_phase = g.cycle_phase;
    const OutputRow& r = rows[i];
    data.row({100.0 * g.cycle_phase, r.qs[0] * kDegrees, r.qs[1] * kDegrees, g.other_leg_q[0] * kDegrees,
              g.other_leg_q[1] * kDegrees, r.qrs[0] * kDegrees, r.qrs[1] * kDegrees});
  }
  write_text_file(data_path, data.text());
  std::ostringstream script = script_header(options, png);
  script << multiplot(1, 2, "Gait: joints against the gait cycle (after the warm-up)", scenario, options,
                      0.80, 0.1)
         << title_above_key(2) << "set xlabel 'gait cycle [%]'\nset xrange [0:100]\n";
  const std::string d = gnuplot_path(data_path);
  for (int joint = 0; joint < 2; ++joint) {
    const std::string j = std::to_string(joint + 1);
    script << "set title " << gnuplot_string(joint == 0 ? "(a) hip q_1" : "(b) knee q_2") << "\n"
           << "set ylabel 'q_" << j << " [deg]'\n"
           << "plot " << d << " using 1:" << 6 + joint << " with lines dt 4 lw 1.5 lc rgb '"
           << kReferenceColour << "' title 'reference q_{rs" << j << "}'";
    if (result.has_other_leg) {
      script << ", \\\n  " << d << " using 1:" << 4 + joint << " with lines lw 3 lc rgb '#000000'"
             << " title 'other leg (recorded)'";
    }
    script << ", \\\n  " << d << " using 1:" << 2 + joint << " with lines lw 1.5 lc rgb '" << kSlaveColour
           << "' title 'slave q_{s" << j << "}'\n";
  }
  script << "unset multiplot\n";
  return script.str();
}

/// The period the delay is made from, and the synchronization errors.
std::string gait_sync_script(const Scenario& scenario, const SimulationResult& result,
                             const FigureOptions& options, const std::filesystem::path& png,
                             const std::filesystem::path& work) {
  const OutputRows& rows = result.rows;
  const std::filesystem::path data_path = work / "gait_sync.dat";
  DataText data;  // 1 t, 2 period, 3 trusted, 4-5 es, 6-7 other - slave (degrees), 8 safe
  for (const std::size_t i : plotted_rows(rows, rows.back().t, kMaxPointsPerCurve)) {
    const OutputRow& r = rows[i];
    const GaitRow& g = result.gait[i];
    const Vector2 other_error = g.other_leg_q - r.qs;
    data.row({r.t, g.period, g.period_trusted ? g.period : std::nan(""), r.es[0] * kDegrees,
              r.es[1] * kDegrees, result.has_other_leg ? other_error[0] * kDegrees : std::nan(""),
              result.has_other_leg ? other_error[1] * kDegrees : std::nan(""), g.safe_state ? 1.0 : 0.0});
  }
  write_text_file(data_path, data.text());
  std::ostringstream script = script_header(options, png);
  const std::string d = gnuplot_path(data_path);
  script << multiplot(3, 1, "Gait: period and synchronization errors", scenario, options, 0.88, 0.12)
         << title_above_key(1) << "unset xlabel\nset xrange [0:" << number(rows.back().t) << "]\n"
         << "set offsets 0, 0, graph 0.08, graph 0.08\n"
         << "set title '(a) the period behind the slave''s delay (half of it)'\n"
         << "set ylabel 'period [s]'\n"
         << "plot " << d << " using 1:2 with lines lw 1.5 lc rgb '#a0a0a0' title 'estimate (warm-up)', \\\n"
         << "  " << d << " using 1:3 with lines lw 2.5 lc rgb '#000000' title 'estimate (trusted)'\n";
  for (int joint = 0; joint < 2; ++joint) {
    const std::string j = std::to_string(joint + 1);
    if (joint == 1) script << "set xlabel 't [s]'\n";
    script << "set title " << gnuplot_string(joint == 0 ? "(b) hip errors" : "(c) knee errors") << "\n"
           << "set ylabel 'error [deg]'\n"
           << "plot " << d << " using 1:" << 4 + joint << " with lines lw 1.5 lc rgb '" << kSlaveColour
           << "' title 'e_{s" << j << "} = q_{rs" << j << "} - q_{s" << j << "}'";
    if (result.has_other_leg) {
      script << ", \\\n  " << d << " using 1:" << 6 + joint << " with lines lw 1.5 lc rgb '#000000'"
             << " title 'other leg - slave'";
    }
    script << "\n";
  }
  script << "unset multiplot\n";
  return script.str();
}

}  // namespace

std::vector<std::filesystem::path> write_figures(const Scenario& scenario, const SimulationResult& result,
                                                 const std::filesystem::path& directory,
                                                 const FigureOptions& options) {
  if (result.rows.size() < 2) {
    throw FigureError("cannot draw figures of a run with fewer than two output rows");
  }
  if (options.width < 100 || options.height < 100 || options.width > 20000 || options.height > 20000) {
    throw FigureError("figure size " + std::to_string(options.width) + "x" + std::to_string(options.height) +
                      " px: expected 100 to 20000 px each way");
  }
  if (options.gnuplot.empty()) {
    throw FigureError("no gnuplot program given: " + std::string(kGnuplotMissingHint));
  }
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) {
    throw FigureError("cannot create the figure directory " + directory.string() + ": " + error.message());
  }

  const TemporaryDirectory work;
  PendingFigures pending;
  using ScriptMaker = std::string (*)(const Scenario&, const SimulationResult&, const FigureOptions&,
                                      const std::filesystem::path&, const std::filesystem::path&);
  const std::array<std::pair<const char*, ScriptMaker>, 3> figures = {
      std::pair{"figure3_legs.png", &figure3_script}, std::pair{"figure4_joints.png", &figure4_script},
      std::pair{"figure5_torques.png", &figure5_script}};
  for (const auto& [name, make_script] : figures) {
    const std::filesystem::path png = pending.add(directory / name);
    draw(options, make_script(scenario, result, options, png, work.path()), name, png, work.path());
  }
  if (result.gait.size() == result.rows.size()) {
    const std::array<std::pair<const char*, ScriptMaker>, 3> gait_figures = {
        std::pair{"gait_joints.png", &gait_joints_script}, std::pair{"gait_cycle.png", &gait_cycle_script},
        std::pair{"gait_sync.png", &gait_sync_script}};
    for (const auto& [name, make_script] : gait_figures) {
      const std::filesystem::path png = pending.add(directory / name);
      draw(options, make_script(scenario, result, options, png, work.path()), name, png, work.path());
    }
  }
  return pending.commit_all();
}

bool gnuplot_available(const std::string& gnuplot) {
  if (gnuplot.empty()) return false;
  const ProcessOutcome outcome = run_program(gnuplot, {"-e", "set terminal pngcairo"}, {});
  return outcome.spawn_error == 0 && WIFEXITED(outcome.wait_status) && WEXITSTATUS(outcome.wait_status) == 0;
}

}  // namespace legsync
