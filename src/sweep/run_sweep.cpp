#include "legsync/sweep/run_sweep.hpp"

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "legsync/io/atomic_file.hpp"
#include "legsync/io/summary_json.hpp"
#include "legsync/io/timeseries_files.hpp"
#include "sweep/sweep_detail.hpp"

namespace legsync {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kStateFormat = "legsync sweep 1";
constexpr const char* kCaseSummaryFile = "summary.json";

/// One process, every case.
class SingleProcess final : public SweepCommunicator {
 public:
  [[nodiscard]] int rank() const override { return 0; }
  [[nodiscard]] int size() const override { return 1; }
  [[nodiscard]] bool all(bool value) override { return value; }
  [[nodiscard]] std::vector<std::string> gather(const std::string& text) override { return {text}; }
};

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::runtime_error("cannot read " + path.string());
  return text.str();
}

fs::path case_folder(const fs::path& out, std::size_t index) {
  return out / kSweepCasesFolder / std::to_string(index);
}

void create_folder(const fs::path& folder) {
  std::error_code error;
  fs::create_directories(folder, error);
  if (error) throw OutputError("cannot create the folder " + folder.string() + ": " + error.message());
}

void remove_or_throw(const fs::path& path, bool recursive) {
  std::error_code error;
  if (recursive) {
    fs::remove_all(path, error);
  } else {
    fs::remove(path, error);
  }
  if (error) throw OutputError("cannot remove " + path.string() + ": " + error.message());
}

/// Removes what a killed writer left: temporaries of atomic writes (name.tmp-PID).
void remove_temporaries(const fs::path& folder) {
  std::error_code error;
  for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    if (it->path().filename().string().find(".tmp-") != std::string::npos) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
  }
}

std::size_t finished_case_count(const fs::path& out) {
  std::size_t count = 0;
  std::error_code error;
  for (fs::directory_iterator it(out / kSweepCasesFolder, error), end; !error && it != end;
       it.increment(error)) {
    std::error_code ignored;
    if (fs::exists(it->path() / kCaseResultFile, ignored)) ++count;
  }
  return count;
}

std::string state_json(const SweepSpec& spec, std::size_t cases) {
  nlohmann::json parameters = nlohmann::json::array();
  for (const SweepParameter& p : spec.parameters) parameters.push_back(p.key);
  const nlohmann::json state = {
      {"format", kStateFormat},      {"spec_hash", spec.hash},
      {"name", spec.name},           {"spec", spec.source.string()},
      {"base", spec.base},           {"design", std::string(to_string(spec.design))},
      {"parameters", parameters},    {"cases", cases},
      {"legsync_version", version()}};
  return state.dump(2) + "\n";
}

/// Rank 0's step 1 of run_sweep: the folder holds this spec's results, or none.
void prepare_folder(const SweepSpec& spec, const fs::path& out, bool restart, std::size_t cases) {
  create_folder(out);
  const fs::path state_path = out / kSweepStateFile;
  std::error_code error;
  if (!restart && fs::exists(state_path, error)) {
    std::string hash;
    try {
      const nlohmann::json state = nlohmann::json::parse(read_file(state_path));
      if (state.value("format", "") != kStateFormat) throw std::runtime_error("not a legsync sweep's state");
      hash = state.at("spec_hash").get<std::string>();
    } catch (const std::exception& e) {
      throw SweepFolderError(
          "cannot read " + state_path.string() + " (" + e.what() +
          "); restart the sweep (legsync sweep --restart) to discard the folder's results");
    }
    if (hash != spec.hash) {
      throw SweepFolderError(
          out.string() + " holds the results of another sweep (spec hash " + hash + ", " +
          std::to_string(finished_case_count(out)) +
          " finished cases): the spec or its base "
          "scenario changed since (hash now " +
          spec.hash +
          "). Restart the sweep (legsync sweep --restart) to discard them, or use another folder");
    }
  }
  if (restart) {
    remove_or_throw(out / kSweepCasesFolder, true);
    remove_or_throw(state_path, false);
  }
  // A table or figure from before would look like this run's.
  for (const char* name : {kSweepTableFile, kSweepHeatMapFile, kSweepHistogramFile}) {
    remove_or_throw(out / name, false);
  }
  remove_temporaries(out);
  write_file_atomically(out / kSweepSpecCopy, spec.text);
  write_file_atomically(out / kSweepBaseCopy, spec.base_text);
  write_file_atomically(state_path, state_json(spec, cases));
  create_folder(out / kSweepCasesFolder);
}

/// An earlier run's result of this case, when it is valid and complete.
std::optional<CaseResult> earlier_result(const SweepSpec& spec, const SweepCase& sweep_case,
                                         const fs::path& out, const SweepOptions& options) {
  const fs::path folder = case_folder(out, sweep_case.index);
  std::error_code error;
  if (!fs::exists(folder / kCaseResultFile, error)) return std::nullopt;
  try {
    CaseResult result = parse_case_result(read_file(folder / kCaseResultFile), spec.hash);
    if (result.index != sweep_case.index || result.values != sweep_case.values) return std::nullopt;
    if (options.keep_case_files && result.status == CaseStatus::ok) {
      // The files this run keeps, in the format it asks for (an earlier run's may differ).
      if (!fs::exists(folder / kCaseSummaryFile, error)) return std::nullopt;
      for (const std::string_view file : timeseries_files(options.case_timeseries)) {
        if (!fs::exists(folder / file, error)) return std::nullopt;
      }
    }
    result.resumed = true;
    return result;
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable or another spec's: run it again
  }
}

/// Runs one case and writes its files, result.json last (its presence says the case is done).
CaseResult run_and_write(const SweepSpec& spec, const SweepCase& sweep_case, const fs::path& out,
                         const SweepOptions& options) {
  const bool keep = options.keep_case_files;
  sweep_detail::CaseRun run;
  try {
    run = sweep_detail::run_case_keeping(spec, sweep_case, keep);
  } catch (const std::bad_alloc&) {
    run.result = sweep_detail::unfinished_result(sweep_case, CaseStatus::failed, "out of memory");
  }
  const fs::path folder = case_folder(out, sweep_case.index);
  create_folder(folder);
  remove_temporaries(folder);
  // An earlier run's kept files of this case go first (its time series in another format,
  // say): the folder then holds this run's files only.
  std::error_code ignored;
  fs::remove(folder / kCaseSummaryFile, ignored);
  for (const std::string_view file : kTimeseriesFileNames) fs::remove(folder / file, ignored);
  if (keep && run.simulation) {
    write_timeseries_files(folder, run.simulation->rows, options.case_timeseries);
    write_summary_json(folder / kCaseSummaryFile, *run.scenario, *run.simulation, *run.result.metrics);
  }
  write_file_atomically(folder / kCaseResultFile, format_case_result(run.result, spec.hash) + "\n");
  return std::move(run.result);
}

std::string number_text(double value) {
  char buffer[32];
  const double v = value == 0.0 ? 0.0 : value;  // no "-0"
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

std::string optional_text(const std::optional<double>& value) { return value ? number_text(*value) : ""; }

/// A CSV field: quoted (RFC 4180) when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

/// This rank's results as lines "R <json>" (read back from an earlier run) or "N <json>".
std::string pack(const std::vector<CaseResult>& results, const std::string& hash) {
  std::string text;
  for (const CaseResult& r : results) {
    text += r.resumed ? "R " : "N ";
    text += format_case_result(r, hash);
    text += '\n';
  }
  return text;
}

void unpack(const std::string& text, const std::string& hash, std::vector<std::optional<CaseResult>>& into) {
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + at, end - at);
    if (line.size() < 2) throw std::runtime_error("a malformed result from another rank");
    CaseResult result = parse_case_result(line.substr(2), hash);
    result.resumed = line[0] == 'R';
    if (result.index >= into.size() || into[result.index]) {
      throw std::runtime_error("case " + std::to_string(result.index) +
                               " came from two ranks or does not exist");
    }
    into[result.index] = std::move(result);
    at = end + 1;
  }
}

}  // namespace

int sweep_threads(int requested) noexcept {
  if (requested > 0) return requested;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    const int count = CPU_COUNT(&set);
    if (count > 0) return count;
  }
  return static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
}

std::string format_sweep_table(const SweepSpec& spec, std::span<const CaseResult> results) {
  std::string text = "case";
  // Appended piece by piece (GCC 12's -Wrestrict misfires on "," + std::string).
  const auto cell = [&text](std::string_view value) {
    text += ',';
    text += value;
  };
  for (const SweepParameter& p : spec.parameters) cell(csv_field(p.key));
  text +=
      ",status,sync_time_1,sync_time_2,tracking_time_1,tracking_time_2,rms_es_1,rms_es_2,max_abs_tau_s_1,"
      "max_abs_tau_s_2";
  if (spec.compares_other_leg) text += ",rms_other_leg_1,rms_other_leg_2";
  text += ",steps,wall_time_s,message\n";
  for (const CaseResult& r : results) {
    text += std::to_string(r.index);
    for (const double v : r.values) cell(number_text(v));
    cell(to_string(r.status));
    if (r.status == CaseStatus::ok && r.metrics) {
      const RunMetrics& m = *r.metrics;
      for (const auto& t : m.sync_time) cell(optional_text(t));
      for (const auto& t : m.tracking_time) cell(optional_text(t));
      for (int j = 0; j < 2; ++j) cell(number_text(m.rms_es[j]));
      for (int j = 0; j < 2; ++j) cell(number_text(m.max_abs_tau_s[j]));
      if (spec.compares_other_leg) {
        for (int j = 0; j < 2; ++j) cell(r.other_leg ? number_text(r.other_leg->rms_slave[j]) : "");
      }
      cell(std::to_string(r.statistics.accepted_steps));
    } else {
      text += spec.compares_other_leg ? ",,,,,,,,,,," : ",,,,,,,,,";
    }
    cell(number_text(r.wall_time_s));
    std::string message = r.message;
    if (r.status == CaseStatus::ok) {
      for (const std::string& w : r.warnings) {
        if (!message.empty()) message += "; ";
        message += w;
      }
    }
    cell(csv_field(message));
    text += '\n';
  }
  return text;
}

SweepSummary run_sweep(const SweepSpec& spec, const SweepOptions& options) {
  const auto start = Clock::now();
  SingleProcess single;
  SweepCommunicator& comm = options.communicator != nullptr ? *options.communicator : single;
  const int rank = comm.rank(), size = comm.size();
  if (size < 1 || rank < 0 || rank >= size) {
    throw std::invalid_argument("sweep rank " + std::to_string(rank) + " of " + std::to_string(size) +
                                ": expected 0 <= rank < size");
  }
  if (options.out.empty()) throw std::invalid_argument("a sweep needs an output folder (SweepOptions::out)");
  if (!(options.progress_interval_s > 0.0)) {
    throw std::invalid_argument("SweepOptions::progress_interval_s must be > 0");
  }
  const fs::path& out = options.out;
  const std::vector<SweepCase> cases = expand_cases(spec);

  // 1. Rank 0 prepares the folder; the others wait for it.
  std::exception_ptr failure;
  if (rank == 0) {
    try {
      prepare_folder(spec, out, options.restart, cases.size());
    } catch (...) {
      failure = std::current_exception();
    }
  }
  if (!comm.all(failure == nullptr)) {
    if (failure) std::rethrow_exception(failure);
    throw std::runtime_error("rank 0 could not prepare the sweep folder " + out.string());
  }

  // 2. This rank's cases, those an earlier run finished read back.
  std::vector<std::size_t> mine;
  for (std::size_t i = static_cast<std::size_t>(rank); i < cases.size();
       i += static_cast<std::size_t>(size)) {
    mine.push_back(i);
  }
  std::vector<std::optional<CaseResult>> local(mine.size());
  std::vector<std::size_t> pending;  // positions in `mine`
  try {
    for (std::size_t k = 0; k < mine.size(); ++k) {
      if (options.restart && rank != 0) remove_or_throw(case_folder(out, mine[k]), true);
      local[k] = earlier_result(spec, cases[mine[k]], out, options);
      if (!local[k]) pending.push_back(k);
    }
  } catch (...) {
    failure = std::current_exception();
  }
  const std::size_t skipped = mine.size() - pending.size();

  // 3. The pending cases on a pool of threads taking case indices from a shared queue.
  SweepSummary summary;
  summary.cases = cases.size();
  summary.threads =
      pending.empty() ? 0 : std::min(sweep_threads(options.threads), static_cast<int>(pending.size()));
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t done = 0, failed = 0;
  int workers_running = summary.threads;
  std::atomic<std::size_t> next{0};
  const auto pool_start = Clock::now();
  const auto snapshot = [&](bool finished) {
    SweepProgress p;
    p.total = mine.size();
    p.skipped = skipped;
    p.done = done;
    p.failed = failed;
    p.elapsed_s = std::chrono::duration<double>(Clock::now() - pool_start).count();
    if (done > 0)
      p.remaining_s = p.elapsed_s / static_cast<double>(done) * static_cast<double>(pending.size() - done);
    p.finished = finished;
    return p;
  };
  if (!failure && summary.threads > 0) {
    std::vector<std::jthread> workers;
    const auto work = [&](std::stop_token token) {
      while (!token.stop_requested() && !options.stop.stop_requested()) {
        const std::size_t position = next.fetch_add(1);
        if (position >= pending.size()) break;
        const std::size_t k = pending[position];
        try {
          CaseResult result = run_and_write(spec, cases[mine[k]], out, options);
          const std::lock_guard lock(mutex);
          failed += result.status == CaseStatus::ok ? 0 : 1;
          local[k] = std::move(result);
          ++done;
        } catch (...) {
          const std::lock_guard lock(mutex);
          if (!failure) failure = std::current_exception();
          next.store(pending.size());  // the others stop after their case
        }
        changed.notify_all();
      }
      {
        const std::lock_guard lock(mutex);
        --workers_running;
      }
      changed.notify_all();
    };
    workers.reserve(static_cast<std::size_t>(summary.threads));
    for (int t = 0; t < summary.threads; ++t) workers.emplace_back(work);
    // Progress on this thread, so the callback need not be thread-safe. A callback that
    // throws stops the workers (jthread's destructor) after their running case.
    std::unique_lock lock(mutex);
    auto next_report = Clock::now();
    while (workers_running > 0) {
      changed.wait_until(lock, next_report, [&] { return workers_running == 0; });
      if (workers_running > 0 && Clock::now() >= next_report) {
        next_report = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(options.progress_interval_s));
        if (options.progress) {
          const SweepProgress p = snapshot(false);
          lock.unlock();
          options.progress(p);
          lock.lock();
        }
      }
    }
  }
  if (options.progress && !failure) options.progress(snapshot(true));

  // 4. Every rank's results to rank 0, which writes the table.
  if (!comm.all(failure == nullptr)) {
    if (failure) std::rethrow_exception(failure);
    throw std::runtime_error("another rank of the sweep failed (its message says why)");
  }
  const bool complete_here =
      std::all_of(local.begin(), local.end(), [](const auto& r) { return r.has_value(); });
  summary.complete = comm.all(complete_here);
  std::vector<CaseResult> results;
  if (summary.complete) {
    std::vector<CaseResult> own;
    own.reserve(local.size());
    for (auto& r : local) own.push_back(std::move(*r));
    if (size == 1) {
      results = std::move(own);
    } else {
      const std::vector<std::string> texts = comm.gather(pack(own, spec.hash));
      if (rank == 0) {
        std::vector<std::optional<CaseResult>> all(cases.size());
        for (const std::string& text : texts) unpack(text, spec.hash, all);
        for (std::size_t i = 0; i < all.size(); ++i) {
          if (!all[i]) throw std::runtime_error("no rank returned case " + std::to_string(i));
          results.push_back(std::move(*all[i]));
        }
      } else {
        results = std::move(own);
      }
    }
    if (rank == 0) {
      summary.table = out / kSweepTableFile;
      write_file_atomically(summary.table, format_sweep_table(spec, results));
    }
  } else {
    for (auto& r : local) {
      if (r) results.push_back(std::move(*r));
    }
  }
  for (const CaseResult& r : results) {
    summary.skipped += r.resumed ? 1 : 0;
    summary.ok += r.status == CaseStatus::ok ? 1 : 0;
    summary.failed += r.status == CaseStatus::failed ? 1 : 0;
    summary.invalid += r.status == CaseStatus::invalid ? 1 : 0;
    if (r.status == CaseStatus::ok && r.metrics && (!r.metrics->sync_time[0] || !r.metrics->sync_time[1])) {
      ++summary.never_synchronized;
    }
  }
  summary.results = std::move(results);
  summary.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

}  // namespace legsync
