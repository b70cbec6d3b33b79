#include "cli_support.hpp"

#include <iomanip>
#include <iostream>
#include <sstream>

#include "legsync/io/atomic_file.hpp"

namespace legsync::cli {

namespace fs = std::filesystem;

std::string format_time(const std::optional<double>& t) {
  if (!t) return "never";
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << *t << " s";
  return out.str();
}

std::string format_vector(const Eigen::VectorXd& v, int precision) {
  std::ostringstream out;
  out << std::setprecision(precision) << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out << (i ? ", " : "") << v[i];
  out << "]";
  return out.str();
}

void print_warnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::cerr << "warning: " << w << "\n";
}

void print_metrics(std::ostream& out, const Scenario& scenario, const RunMetrics& metrics) {
  out << "  sync time (slave)      joint 1 " << format_time(metrics.sync_time[0]) << ", joint 2 "
      << format_time(metrics.sync_time[1]) << "  (tolerance " << scenario.sync_tolerance * 100
      << " % of amplitude: " << format_vector(metrics.sync_tolerance, 3) << " rad)\n";
  out << "  tracking time (master) joint 1 " << format_time(metrics.tracking_time[0]) << ", joint 2 "
      << format_time(metrics.tracking_time[1]) << "\n";
  out << "  RMS sync error " << format_vector(metrics.rms_es, 3) << " rad, tracking error "
      << format_vector(metrics.rms_em, 3) << " rad\n";
  out << "  peak torque master " << format_vector(metrics.max_abs_tau_m) << " N m, slave "
      << format_vector(metrics.max_abs_tau_s) << " N m\n";
}

void prepare_output_folder(const fs::path& folder, std::span<const char* const> files) {
  std::error_code error;
  fs::create_directories(folder, error);
  if (error) throw OutputError("cannot create the output folder " + folder.string() + ": " + error.message());
  // Fail now, not after a long run, if the folder cannot be written.
  try {
    write_file_atomically(folder / ".legsync-write-test", "");
  } catch (const OutputError& cannot) {
    throw OutputError("the output folder " + folder.string() + " cannot be written (" + cannot.what() + ")");
  }
  fs::remove(folder / ".legsync-write-test", error);
  for (const char* name : files) {
    fs::remove(folder / name, error);
    if (error)
      throw OutputError("cannot remove the old " + (folder / name).string() + ": " + error.message());
  }
}

void remove_files(const fs::path& folder, std::span<const char* const> files) noexcept {
  std::error_code ignored;
  for (const char* name : files) fs::remove(folder / name, ignored);
}

CLI::Option* add_timeseries_option(CLI::App& command, TimeseriesFormat& format,
                                   const std::string& description) {
  return command
      .add_option_function<std::string>(
          "--timeseries",
          [&format](const std::string& name) { format = *timeseries_format_from_string(name); }, description)
      ->check(CLI::IsMember({"csv", "npy", "both"}));
}

}  // namespace legsync::cli
