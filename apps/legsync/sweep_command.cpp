#include "sweep_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "legsync/io/atomic_file.hpp"
#include "legsync/plot/figures.hpp"
#include "legsync/plot/sweep_figures.hpp"
#include "legsync/sweep/run_sweep.hpp"
#include "sweep_mpi.hpp"

namespace legsync::cli {
namespace {

namespace fs = std::filesystem;

/// "42 s", "3:05", "1:02:03".
std::string clock_text(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buffer[32];
  if (s < 60) {
    std::snprintf(buffer, sizeof buffer, "%ld s", s);
  } else if (s < 3600) {
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld", s / 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  }
  return buffer;
}

/// A live bar with the time left on a terminal; otherwise a line at every tenth of the cases
/// and at least every 30 s, so a log shows the sweep is alive without filling up.
class ProgressDisplay {
 public:
  ProgressDisplay(bool enabled, std::string label)
      : enabled_(enabled), terminal_(::isatty(STDERR_FILENO) != 0), label_("sweep: " + std::move(label)) {}

  void operator()(const SweepProgress& p) {
    if (!enabled_ || p.total == 0) return;
    const std::size_t finished = p.skipped + p.done;
    const double fraction = static_cast<double>(finished) / static_cast<double>(p.total);
    std::ostringstream line;
    line << label_ << finished << "/" << p.total << " cases";
    if (p.skipped > 0 || p.failed > 0) {
      line << " (";
      if (p.skipped > 0) line << p.skipped << " from an earlier run" << (p.failed > 0 ? ", " : "");
      if (p.failed > 0) line << p.failed << " failed";
      line << ")";
    }
    line << ", " << clock_text(p.elapsed_s) << " elapsed";
    if (p.remaining_s && !p.finished) line << ", " << clock_text(*p.remaining_s) << " left";
    if (terminal_) {
      constexpr int kWidth = 24;
      const int filled = static_cast<int>(std::lround(fraction * kWidth));
      std::string bar = "[" + std::string(static_cast<std::size_t>(filled), '#') +
                        std::string(static_cast<std::size_t>(kWidth - filled), '.') + "] ";
      char percent[16];
      std::snprintf(percent, sizeof percent, "%3.0f %% ", 100.0 * fraction);
      const std::string text = "  " + bar + percent + line.str();
      std::fprintf(stderr, "\r%-*s", static_cast<int>(std::max(width_, text.size())), text.c_str());
      width_ = std::max(width_, text.size());
      shown_ = true;
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (p.finished || (fraction < next_fraction_ && now < next_time_)) return;
    while (next_fraction_ <= fraction) next_fraction_ += 0.1;
    next_time_ = now + std::chrono::seconds(30);
    std::fprintf(stderr, "  %s (%.0f %%)\n", line.str().c_str(), 100.0 * fraction);
  }

  void finish() {
    if (shown_) std::fprintf(stderr, "\r%*s\r", static_cast<int>(width_), "");
    shown_ = false;
  }

 private:
  bool enabled_, terminal_;
  std::string label_;
  bool shown_ = false;
  std::size_t width_ = 0;
  double next_fraction_ = 0.1;
  std::chrono::steady_clock::time_point next_time_ =
      std::chrono::steady_clock::now() + std::chrono::seconds(30);
};

void print_summary(const SweepSpec& spec, const SweepSummary& summary, int ranks, const fs::path& out,
                   const std::vector<fs::path>& figures) {
  std::cout << std::setprecision(4);
  std::cout << "legsync sweep: " << spec.name << " (" << to_string(spec.design) << " of "
            << spec.parameters.size() << (spec.parameters.size() == 1 ? " parameter, " : " parameters, ")
            << summary.cases << " cases; ";
  if (ranks > 1) std::cout << ranks << " MPI ranks, rank 0 with ";
  if (summary.threads == 0) {
    std::cout << "nothing to run)\n";
  } else {
    std::cout << summary.threads << (summary.threads == 1 ? " thread)\n" : " threads)\n");
  }
  std::cout << "  " << summary.ok << " ok (" << summary.never_synchronized << " never synchronized), "
            << summary.failed << " failed, " << summary.invalid << " invalid";
  if (summary.skipped > 0) std::cout << "; " << summary.skipped << " finished by an earlier run, skipped";
  std::cout << "\n";
  std::vector<double> times;
  double case_time = 0.0;
  std::size_t ran = 0;
  for (const CaseResult& r : summary.results) {
    if (const auto t = sync_time_of(r, spec.figure_sync_time)) times.push_back(*t);
    if (!r.resumed) {
      case_time += r.wall_time_s;
      ++ran;
    }
  }
  if (!times.empty()) {
    std::sort(times.begin(), times.end());
    std::cout << "  sync time (" << to_string(spec.figure_sync_time) << ") over the " << times.size()
              << " synchronized cases: min " << times.front() << " s, median " << times[times.size() / 2]
              << " s, max " << times.back() << " s\n";
  }
  if (spec.compares_other_leg) {
    // The gait study's measure (docs/gait.md): how close the slave came to the other leg.
    std::array<std::vector<double>, 2> rms;
    for (const CaseResult& r : summary.results) {
      if (!r.other_leg) continue;
      for (std::size_t j = 0; j < 2; ++j) rms[j].push_back(r.other_leg->rms_slave[static_cast<int>(j)]);
    }
    if (!rms[0].empty()) {
      std::cout << "  RMS of the other leg minus the slave over the " << rms[0].size() << " cases scored:";
      for (std::size_t j = 0; j < 2; ++j) {
        std::sort(rms[j].begin(), rms[j].end());
        std::cout << (j == 0 ? " hip" : "; knee") << " min " << rms[j].front() << ", median "
                  << rms[j][rms[j].size() / 2] << ", max " << rms[j].back() << " rad";
      }
      std::cout << "\n";
    }
  }
  std::cout << "  wall time " << std::setprecision(3) << summary.wall_time_s << " s";
  if (ran > 0) std::cout << "; " << case_time / static_cast<double>(ran) << " s per case run now";
  std::cout << "\n  wrote " << (out / kSweepTableFile).string();
  for (const fs::path& f : figures) std::cout << ", " << f.filename().string();
  std::cout << "\n";
}

}  // namespace

CLI::App* add_sweep_subcommand(CLI::App& app, SweepCommandOptions& options) {
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "Run every case of a sweep spec (a grid or a latin hypercube over scenario keys, "
      "docs/sweeps.md) on every core, and on every MPI rank under mpirun; write sweep.csv and a "
      "figure. Started again with the same spec and folder, it skips the finished cases");
  sweep->add_option("spec", options.spec, "Sweep spec file (TOML, docs/sweeps.md)")->required();
  sweep->add_option("-o,--out", options.out, "Sweep folder, created if missing")->capture_default_str();
  sweep->add_option("--threads", options.threads, "Worker threads per process; 0: every core it may use")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));
  CLI::Option* keep = sweep->add_flag("--keep-cases", options.keep_cases,
                                      "Also write each case's timeseries.csv (or --timeseries) and "
                                      "summary.json into cases/<index>/");
  add_timeseries_option(*sweep, options.case_timeseries,
                        "With --keep-cases, which time series each case keeps: csv (timeseries.csv; the "
                        "default), npy (timeseries.npy, as `legsync run --timeseries npy`) or both")
      ->needs(keep);
  sweep->add_flag("--restart", options.restart,
                  "Discard the folder's results (also another spec's) and run every case again");
  sweep->add_flag(
      "--no-figures", [&options](std::int64_t) { options.figures = false; },
      "Skip the figure (no gnuplot needed)");
  sweep->add_flag("-q,--quiet", options.quiet, "Print nothing but errors");
  return sweep;
}

int sweep_command(const SweepCommandOptions& options, int& argc, char**& argv) {
  std::unique_ptr<SweepCommunicator> mpi;
  try {
    mpi = join_mpi(argc, argv);
  } catch (const std::exception& error) {
    std::cerr << "legsync sweep: cannot join MPI: " << error.what() << "\n";
    return kExitRunFailed;
  }
  const int rank = mpi ? mpi->rank() : 0;
  const int ranks = mpi ? mpi->size() : 1;
  const std::string who =
      ranks > 1 ? "legsync sweep (rank " + std::to_string(rank) + "): " : "legsync sweep: ";

  // Every rank reads the spec; they go on only if all could (a file missing on one host must
  // not leave the others waiting).
  std::optional<SweepSpec> spec;
  std::string refusal;
  try {
    spec = read_sweep_spec(options.spec);
    (void)expand_cases(*spec);  // a grid too large is refused now, naming the design
  } catch (const std::invalid_argument& error) {
    refusal = error.what();
  }
  if (mpi ? !mpi->all(refusal.empty()) : !refusal.empty()) {
    // Rank 0 speaks for all; another rank only when its refusal is its own.
    const bool rank0_read_it = mpi ? mpi->all(rank != 0 || refusal.empty()) : false;
    if (!refusal.empty() && (rank == 0 || rank0_read_it))
      std::cerr << who << "bad input: " << refusal << "\n";
    return kExitBadInput;
  }
  bool figures = options.figures && rank == 0;
  if (figures && !gnuplot_available()) {
    std::cerr << who
              << "gnuplot with PNG output is needed for the figure: install it (apt-get install gnuplot-nox) "
                 "or run "
                 "with --no-figures\n";
    if (ranks == 1) return kExitRunFailed;
    figures = false;  // the other ranks are already on their way: the table without the figure
  }

  ProgressDisplay progress(!options.quiet && rank == 0,
                           ranks > 1 ? "rank 0 of " + std::to_string(ranks) + ": " : std::string());
  SweepOptions sweep_options;
  sweep_options.out = options.out;
  sweep_options.threads = options.threads;
  sweep_options.keep_case_files = options.keep_cases;
  sweep_options.case_timeseries = options.case_timeseries;
  sweep_options.restart = options.restart;
  sweep_options.progress = [&progress](const SweepProgress& p) { progress(p); };
  sweep_options.communicator = mpi.get();
  SweepSummary summary;
  try {
    summary = run_sweep(*spec, sweep_options);
    progress.finish();
  } catch (const std::invalid_argument& error) {
    progress.finish();
    std::cerr << who << "bad input: " << error.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& error) {
    progress.finish();
    std::cerr << who << "the sweep failed: " << error.what() << "\n";
    return kExitRunFailed;
  }
  if (rank != 0) return kExitSuccess;

  std::vector<fs::path> written;
  int status = kExitSuccess;
  if (figures) {
    try {
      written.push_back(write_sweep_figure(*spec, summary.results, options.out));
    } catch (const std::exception& error) {
      std::cerr << who << "the figure failed (sweep.csv is complete): " << error.what() << "\n";
      status = kExitRunFailed;
    }
  }
  if (!options.quiet) print_summary(*spec, summary, ranks, options.out, written);
  return status;
}

}  // namespace legsync::cli
