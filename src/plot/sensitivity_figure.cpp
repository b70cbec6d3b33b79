#include <locale>
#include <sstream>

#include "gnuplot.hpp"
#include "legsync/sim/sensitivity.hpp"

namespace legsync {

std::filesystem::path write_sensitivity_figure(const Scenario& scenario,
                                               const std::vector<SensitivityCase>& cases,
                                               const std::filesystem::path& png,
                                               const FigureOptions& options) {
  using plot_detail::gnuplot_path;
  using plot_detail::gnuplot_string;
  using plot_detail::number;
  constexpr double kDegrees = 180.0 / 3.14159265358979323846;
  const plot_detail::TemporaryDirectory work;
  plot_detail::PendingFigures pending;
  const std::filesystem::path drawn = pending.add(png);
  bool other_leg = false;
  std::string data;
  for (const char* varied : {"noise", "latency"}) {
    for (const SensitivityCase& c : cases) {
      if (c.varied != varied) continue;
      other_leg = other_leg || c.rms_other_leg.norm() > 0.0;
      const double x = c.varied == "noise" ? c.value * kDegrees : c.value * 1e3;
      if (!c.ok) {
        data += number(x) + " ? ? ? ? 1\n";
        continue;
      }
      data += number(x) + " " + number(c.rms_sync_error[0] * kDegrees) + " " +
              number(c.rms_sync_error[1] * kDegrees) + " " + number(c.rms_other_leg[0] * kDegrees) + " " +
              number(c.rms_other_leg[1] * kDegrees) + (c.safe_state ? " 1\n" : " 0\n");
    }
    data += "\n\n";
  }
  const std::filesystem::path data_path = work.path() / "sensitivity.dat";
  plot_detail::write_text_file(data_path, data);
  const std::string d = gnuplot_path(data_path);
  std::ostringstream script;
  script.imbue(std::locale::classic());
  script
      << plot_detail::script_head(options.width, options.height * 6 / 10, 14, drawn)
      << "set grid lc rgb '#d8d8d8'\n"
      << "set multiplot layout 1,2 title "
      << gnuplot_string("Synchronization error against sensor noise and latency — scenario \"" +
                        scenario.name + "\" (RMS after the warm-up; x: the watchdog's safe state)")
      << " noenhanced\nset key top left Left reverse box\nset ylabel 'RMS error [deg]'\nset yrange [0:*]\n";
  for (int panel = 0; panel < 2; ++panel) {
    script << "set title "
           << gnuplot_string(panel == 0 ? "(a) noise on both legs' sensors"
                                        : "(b) latency of both legs' sensors")
           << "\nset xlabel "
           << gnuplot_string(panel == 0 ? "noise standard deviation [deg]" : "latency [ms]") << "\n"
           << "plot " << d << " index " << panel
           << " using 1:2 with linespoints lw 2 pt 7 lc rgb '#d0202a' title 'e_{s1} hip', \\\n"
           << "  " << d << " index " << panel
           << " using 1:3 with linespoints lw 2 pt 5 lc rgb '#1f5fbf' title 'e_{s2} knee'";
    if (other_leg) {
      script << ", \\\n  " << d << " index " << panel
             << " using 1:4 with linespoints dt 2 lw 2 pt 6 lc rgb '#d0202a' title 'other leg - slave, hip', "
                "\\\n"
             << "  " << d << " index " << panel
             << " using 1:5 with linespoints dt 2 lw 2 pt 4 lc rgb '#1f5fbf' title 'other leg - slave, knee'";
    }
    script << ", \\\n  " << d << " index " << panel
           << " using 1:($6 > 0 ? $2 : 1/0) with points pt 2 ps 3 lc rgb '#000000' notitle\n";
  }
  script << "unset multiplot\n";
  plot_detail::draw(options, script.str(), "sensitivity.png", drawn, work.path());
  return pending.commit_all().front();
}

}  // namespace legsync
