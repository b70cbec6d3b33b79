// A whole sweep: every case on a pool of threads (and, through a communicator, on several MPI
// ranks), each result written as it completes so that a sweep started again resumes, and the
// table sweep.csv in case order. docs/sweeps.md describes the folder it writes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>
#include <stop_token>
#include <string>
#include <vector>

#include "legsync/io/timeseries_files.hpp"
#include "legsync/sweep/case_result.hpp"
#include "legsync/sweep/sweep_cases.hpp"
#include "legsync/sweep/sweep_spec.hpp"

namespace legsync {

/// The files of a sweep folder.
inline constexpr const char* kSweepTableFile = "sweep.csv";         ///< one row per case, in case order
inline constexpr const char* kSweepStateFile = "sweep_state.json";  ///< the spec's hash, the case count
inline constexpr const char* kSweepSpecCopy = "spec.toml";          ///< the spec's text, as run
inline constexpr const char* kSweepBaseCopy = "base.toml";          ///< the base scenario's text, as run
inline constexpr const char* kSweepCasesFolder = "cases";           ///< cases/<index>/
inline constexpr const char* kCaseResultFile = "result.json";       ///< in cases/<index>/, always
inline constexpr const char* kSweepHeatMapFile = "sweep_sync_time.png";
inline constexpr const char* kSweepHistogramFile = "sweep_sync_time_histogram.png";

/// The sweep folder holds the results of another spec (or a state file it cannot read), and
/// the sweep was not told to restart.
class SweepFolderError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// How the processes of a sweep spread over MPI ranks talk (the command line implements it
/// with MPI; any other transport can). Every method but rank() and size() is collective:
/// every rank calls it, in the same order, from the thread that called run_sweep.
class SweepCommunicator {
 public:
  virtual ~SweepCommunicator() = default;
  [[nodiscard]] virtual int rank() const = 0;  ///< 0 .. size() - 1; rank 0 writes sweep.csv
  [[nodiscard]] virtual int size() const = 0;  ///< the number of ranks, >= 1
  /// Whether every rank passed true.
  [[nodiscard]] virtual bool all(bool value) = 0;
  /// Every rank's text, in rank order, on rank 0; an empty vector on the others.
  [[nodiscard]] virtual std::vector<std::string> gather(const std::string& text) = 0;
};

/// Where a sweep is, for a progress display (of this rank's cases).
struct SweepProgress {
  std::size_t total = 0;    ///< this rank's cases
  std::size_t skipped = 0;  ///< finished by an earlier run (read back, not run)
  std::size_t done = 0;     ///< finished by this run (ok, failed or invalid)
  std::size_t failed = 0;   ///< of done: failed or invalid
  double elapsed_s = 0.0;   ///< since the first case started, s
  /// The time left at the rate of this run's cases so far, s; none before the first is done.
  std::optional<double> remaining_s;
  bool finished = false;  ///< the last call: every case of this rank is done (or the sweep stopped)
};

struct SweepOptions {
  std::filesystem::path out;  ///< the sweep folder, created if missing
  /// Worker threads of this process; 0: one per core this process may run on
  /// (sched_getaffinity, so an MPI rank bound to one core takes one).
  int threads = 0;
  /// Also write each ok case's time series and summary.json into cases/<index>/.
  bool keep_case_files = false;
  /// Which time series files a kept case has: timeseries.csv, timeseries.npy or both.
  TimeseriesFormat case_timeseries = TimeseriesFormat::csv;
  /// Discard the folder's results (of any spec) and run every case again.
  bool restart = false;
  /// Called on the thread that called run_sweep, about every progress_interval_s and once at
  /// the end (finished = true). It may throw to abandon the sweep of a single process (after
  /// the running cases); with a communicator it must not (the other ranks would wait).
  std::function<void(const SweepProgress&)> progress;
  double progress_interval_s = 0.5;  ///< s
  /// The ranks of a multi-process sweep; null: this process runs every case. Rank r runs the
  /// cases whose index % size == r.
  SweepCommunicator* communicator = nullptr;
  /// A stop request ends the sweep after the cases running then; their results are kept and
  /// the table is not written (a later run resumes).
  std::stop_token stop;
};

struct SweepSummary {
  /// Rank 0 (or a single process): every case's result, in case order. Other ranks: their own.
  std::vector<CaseResult> results;
  std::size_t cases = 0;                        ///< in the whole sweep
  std::size_t skipped = 0;                      ///< of results: read back from an earlier run
  std::size_t ok = 0, failed = 0, invalid = 0;  ///< of results, by status
  std::size_t never_synchronized = 0;           ///< of the ok results: a slave joint that never synchronized
  int threads = 0;                              ///< the worker threads this process used
  double wall_time_s = 0.0;                     ///< of this process's run_sweep, s
  /// Whether every case finished (false after a stop request); the table is written only then.
  bool complete = false;
  std::filesystem::path table;  ///< out/sweep.csv, on rank 0 once complete; empty otherwise
};

/// Runs a sweep into options.out:
///  1. rank 0 checks the folder: sweep_state.json holds the hash of the spec and base text of
///     the results there; another hash is refused (SweepFolderError) unless options.restart,
///     which removes them. It removes any old sweep.csv and figures (a killed sweep leaves none
///     that could pass for complete) and writes sweep_state.json, spec.toml and base.toml.
///  2. each case of this rank with a valid cases/<index>/result.json (same hash, same values;
///     with keep_case_files, an ok case's summary.json and case_timeseries's files too) is
///     skipped and reported as such;
///  3. the others run on a pool of worker threads (a shared queue of case indices); each
///     result is written to cases/<index>/result.json atomically as it completes;
///  4. the results are gathered to rank 0, which writes sweep.csv (format_sweep_table)
///     atomically.
/// The table does not depend on the number of threads or ranks, nor on resuming: it is in case
/// order and each case's result depends only on the case (wall_time_s aside).
/// Throws SweepFolderError, OutputError (a file that cannot be written), std::invalid_argument
/// (bad options); on a rank other than 0, std::runtime_error when another rank failed.
[[nodiscard]] SweepSummary run_sweep(const SweepSpec& spec, const SweepOptions& options);

/// sweep.csv's text: a header, then one row per result in the order given:
/// case, the parameters (by key), status, sync_time_1, sync_time_2, tracking_time_1,
/// tracking_time_2, rms_es_1, rms_es_2, max_abs_tau_s_1, max_abs_tau_s_2, steps, wall_time_s,
/// message (the failure, or an ok case's warnings joined by "; "). Numbers are the shortest
/// decimals that read back to the same double; a time never reached and any measure of a case
/// that is not ok are empty; a message with a comma, quote or line break is quoted (RFC 4180).
[[nodiscard]] std::string format_sweep_table(const SweepSpec& spec, std::span<const CaseResult> results);

/// The worker threads `requested` means: itself when > 0, else the cores this process may run on.
[[nodiscard]] int sweep_threads(int requested) noexcept;

}  // namespace legsync
