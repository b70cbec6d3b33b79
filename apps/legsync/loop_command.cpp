// `legsync loop` (issue 4, "The controller as a component"): the master's and the slave's
// SlidingModeController in a soft real-time loop against the simulated plant. The loop's
// core, control and plant steps into a pre-sized log, is the library's
// legsync::ControllerLoop (legsync/realtime/controller_loop.hpp); this file is its timing.
//
// Every tick k is released at start + k T (T = 1 / rate), an absolute deadline slept to with
// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), so lateness never accumulates. A tick
// runs ControllerLoop::control(k) and step(k): the simulated plant thus advances in step with
// the wall clock. Nothing in the loop allocates, locks or does I/O (tests/realtime counts the
// allocations): every buffer is sized before it starts, and the files are written after.
// A late tick is not skipped: the next sleep returns at once and the loop catches up.
//
// Before the loop the process asks for SCHED_FIFO and mlockall(MCL_CURRENT | MCL_FUTURE), and
// says whether each was granted and, if not, why; both are given back after the loop.
#include "loop_command.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "legsync/control/controller.hpp"
#include "legsync/io/atomic_file.hpp"
#include "legsync/io/loop_summary_json.hpp"
#include "legsync/io/scenario_reader.hpp"
#include "legsync/io/timeseries_files.hpp"
#include "legsync/metrics/sync_metrics.hpp"
#include "legsync/model/kinematics.hpp"
#include "legsync/plot/jitter_histogram.hpp"
#include "legsync/realtime/controller_loop.hpp"
#include "legsync/sim/stiffness.hpp"

namespace legsync::cli {
namespace {

namespace fs = std::filesystem;

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBad = 2;

/// The files a loop writes; removed before a new loop so a failed one leaves none behind.
constexpr const char* kLoopFiles[] = {"loop.csv", "timeseries.csv", "timeseries.npy", "loop_summary.json",
                                      "loop_jitter.png"};

/// A bound on the pre-sized log (about 300 bytes a tick): 2e6 ticks is 33 min at 1 kHz.
constexpr long kMaxTicks = 2'000'000;
/// The plant's RK4 substep when --substeps is not given: at most this long, s.
constexpr double kDefaultMaxSubstep = 1e-4;
/// Stack touched before the loop so it does not fault in it, bytes.
constexpr std::size_t kStackPrefault = 256 * 1024;
constexpr std::int64_t kNanosecondsPerSecond = 1'000'000'000;

std::int64_t now_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNanosecondsPerSecond + ts.tv_nsec;
}

void sleep_until(std::int64_t deadline_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNanosecondsPerSecond);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNanosecondsPerSecond);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

volatile unsigned char stack_sink = 0;  // keeps the prefault from being optimized away

void prefault_stack() noexcept {
  volatile unsigned char buffer[kStackPrefault];
  unsigned char sum = 0;
  for (std::size_t i = 0; i < kStackPrefault; i += 4096) {
    buffer[i] = 1;
    sum = static_cast<unsigned char>(sum + buffer[i]);
  }
  stack_sink = sum;
}

/// The scheduling policy before the loop, to give back after it.
struct SchedulingBefore {
  int policy = SCHED_OTHER;
  sched_param param{};
};

RealtimeGrant request_fifo(int priority, SchedulingBefore& before) {
  before.policy = ::sched_getscheduler(0);
  ::sched_getparam(0, &before.param);
  sched_param param{};
  param.sched_priority = priority;
  // Made first: nothing allocates once the policy is real-time.
  std::string granted = "granted, priority " + std::to_string(priority);
  if (::sched_setscheduler(0, SCHED_FIFO, &param) == 0) return {true, std::move(granted)};
  const int error = errno;
  std::string detail = "not granted: sched_setscheduler(SCHED_FIFO, " + std::to_string(priority) +
                       ") failed: " + std::strerror(error);
  if (error == EPERM) {
    rlimit limit{};
    ::getrlimit(RLIMIT_RTPRIO, &limit);
    detail += " (RLIMIT_RTPRIO is " + std::to_string(limit.rlim_cur) +
              "; needs root, CAP_SYS_NICE or `ulimit -r " + std::to_string(priority) + "`)";
  }
  return {false, detail + "; the loop runs at normal priority"};
}

void restore_scheduling(const SchedulingBefore& before) noexcept {
  ::sched_setscheduler(0, before.policy, &before.param);
}

RealtimeGrant lock_memory() {
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return {true, "granted (MCL_CURRENT | MCL_FUTURE)"};
  const int error = errno;
  std::string detail =
      std::string("not granted: mlockall(MCL_CURRENT | MCL_FUTURE) failed: ") + std::strerror(error);
  if (error == ENOMEM || error == EPERM) {
    rlimit limit{};
    ::getrlimit(RLIMIT_MEMLOCK, &limit);
    detail += " (RLIMIT_MEMLOCK is " +
              (limit.rlim_cur == RLIM_INFINITY ? std::string("unlimited") : std::to_string(limit.rlim_cur)) +
              " bytes; needs root, CAP_IPC_LOCK or `ulimit -l unlimited`)";
  }
  return {false, detail + "; pages may fault in the loop"};
}

/// When a tick woke up and finished, ns after tick 0's release.
struct TickTiming {
  std::int64_t wake = 0;
  std::int64_t done = 0;
};

/// The nearest-rank percentile q of sorted values.
double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

TimingDistribution distribution(std::vector<double> values) {
  TimingDistribution d;
  if (values.empty()) return d;
  std::sort(values.begin(), values.end());
  d.p50 = percentile(values, 0.5);
  d.p99 = percentile(values, 0.99);
  d.max = values.back();
  double sum = 0.0;
  for (const double v : values) sum += v;
  d.mean = sum / static_cast<double>(values.size());
  return d;
}

std::string format_us(const TimingDistribution& d) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << "p50 " << d.p50 << " us, p99 " << d.p99 << " us, max " << d.max
      << " us";
  return out.str();
}

void append_number(std::string& text, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value == 0.0 ? 0.0 : value);
  text.append(buffer, result.ptr);
}

std::string text(double value) {
  std::ostringstream out;
  out << std::setprecision(10) << value;
  return out.str();
}

/// Ticks of `rate` x `duration`, or a message saying why the pair is refused.
std::optional<long> tick_count(double rate, double duration, std::string& message) {
  if (!std::isfinite(rate) || rate <= 0.0 || rate > 100000.0) {
    message = "--rate: got " + text(rate) + ", expected a rate > 0 and <= 100000 Hz";
    return std::nullopt;
  }
  if (!std::isfinite(duration) || duration <= 0.0) {
    message = "--duration: got " + text(duration) + ", expected a duration > 0 s";
    return std::nullopt;
  }
  const double exact = rate * duration;
  const double whole = std::round(exact);
  if (whole < 1.0 || std::abs(exact - whole) > 1e-9 * std::max(1.0, whole)) {
    message = "--rate x --duration = " + text(exact) + " ticks: expected a whole number of at least 1";
    return std::nullopt;
  }
  if (whole > static_cast<double>(kMaxTicks)) {
    message = "--rate x --duration = " + std::to_string(static_cast<long>(whole)) +
              " ticks: expected at most " + std::to_string(kMaxTicks) +
              " (the log is sized before the loop starts)";
    return std::nullopt;
  }
  return static_cast<long>(whole);
}

}  // namespace

CLI::App* add_loop_subcommand(CLI::App& app, LoopOptions& options) {
  CLI::App* loop = app.add_subcommand(
      "loop",
      "Run both legs' controllers in a soft real-time loop (absolute-deadline sleeps; SCHED_FIFO "
      "and locked memory when permitted) against the simulated plant stepped in real time; report "
      "the loop's period jitter, wake-up latency and missed deadlines and the sync metrics of `run`");
  loop->add_option("scenario", options.scenario, "Scenario file; default: the embedded paper scenario");
  loop->add_option("--rate", options.rate, "Control rate, Hz")->capture_default_str();
  loop->add_option("--duration", options.duration, "Duration, s (rate x duration: a whole number of ticks)")
      ->capture_default_str();
  loop->add_option("-o,--out", options.out, "Output folder, created if missing")->capture_default_str();
  loop->add_flag(
      "--no-figures", [&options](std::int64_t) { options.figures = false; },
      "Skip loop_jitter.png (no gnuplot needed)");
  loop->add_option("--priority", options.priority, "SCHED_FIFO priority to ask for")
      ->capture_default_str()
      ->check(CLI::Range(1, 99));
  loop->add_option("--substeps", options.substeps,
                   "RK4 steps of the plant per control period (default: each at most 0.1 ms)")
      ->check(CLI::Range(1, 100000));
  add_timeseries_option(
      *loop, options.timeseries,
      "Which time series of the loop's plant to write: csv (timeseries.csv, as `legsync run`'s; "
      "the default), npy (timeseries.npy) or both");
  loop->add_flag("-q,--quiet", options.quiet, "Print nothing but errors");
  return loop;
}

int loop_command(const LoopOptions& options) {
  std::optional<Scenario> loaded;
  std::optional<MasterTrajectory> checked_path;
  std::vector<std::string> warnings;
  std::string refusal;
  const std::optional<long> ticks = tick_count(options.rate, options.duration, refusal);
  if (!ticks) {
    std::cerr << "legsync loop: bad input: " << refusal << "\n";
    return kExitBad;
  }
  try {
    loaded = options.scenario.empty() ? paper_scenario() : read_scenario_file(options.scenario);
    // The path is checked over the loop's duration, not the scenario's.
    loaded->simulation.duration = options.duration;
    warnings = validate_settings(*loaded);
    checked_path = make_trajectory(*loaded);
  } catch (const std::invalid_argument& error) {
    std::cerr << "legsync loop: bad input: " << error.what() << "\n";
    return kExitBad;
  }
  const Scenario& scenario = *loaded;
  const double period = 1.0 / options.rate;
  const int substeps = options.substeps > 0
                           ? options.substeps
                           : std::max(1, static_cast<int>(std::ceil(period / kDefaultMaxSubstep - 1e-9)));
  const long n = *ticks;
  const fs::path out = options.out;

  try {
    if (options.figures && !gnuplot_available()) {
      std::cerr << "legsync loop: gnuplot with PNG output is needed for the jitter histogram: install it "
                   "(apt-get install gnuplot-nox) or run with --no-figures\n";
      return kExitFailed;
    }
    prepare_output_folder(out, kLoopFiles);
    if (!options.quiet)
      print_warnings(controller_rate_warnings(stiffness_along_path(scenario), options.rate));

    // Everything the loop touches, sized now.
    ControllerLoop loop(scenario, *checked_path, options.rate, n, substeps);
    std::vector<TickTiming> timing(static_cast<std::size_t>(n));
    std::vector<std::int64_t> release(static_cast<std::size_t>(n) + 1);
    const double period_ns = static_cast<double>(kNanosecondsPerSecond) / options.rate;
    for (long k = 0; k <= n; ++k) {
      release[static_cast<std::size_t>(k)] =
          static_cast<std::int64_t>(std::llround(static_cast<double>(k) * period_ns));
    }

    SchedulingBefore before;
    const RealtimeGrant locked = lock_memory();
    const RealtimeGrant fifo = request_fifo(options.priority, before);
    prefault_stack();
    loop.warm_up();

    // The loop. No allocation, no lock, no I/O from here to its end.
    long completed = 0;
    bool diverged = false;
    const std::int64_t start = now_ns() + std::max<std::int64_t>(release[1], 1'000'000);
    const auto wall_start = now_ns();
    for (long k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      sleep_until(start + release[i]);
      const std::int64_t wake = now_ns();
      loop.control(k);
      loop.step(k);
      const std::int64_t done = now_ns();
      timing[i] = {wake - start, done - start};
      completed = k + 1;
      if (!loop.state_finite()) {
        diverged = true;
        break;
      }
    }
    const double wall_time_s = static_cast<double>(now_ns() - wall_start) / 1e9;
    if (fifo.granted) restore_scheduling(before);
    if (locked.granted) ::munlockall();

    if (diverged) {
      std::cerr << "legsync loop: the run failed: the plant's state stopped being finite at t = "
                << static_cast<double>(completed) * period
                << " s (is the rate too low for the controller's gain and boundary layer?)\nno results were "
                   "written to "
                << out.string() << "\n";
      return kExitFailed;
    }
    loop.control(n);  // the last row, at t = duration (its torques are not applied)

    // The loop's timing.
    std::vector<double> latency_us, jitter_us, compute_us;
    latency_us.reserve(timing.size());
    jitter_us.reserve(timing.size());
    compute_us.reserve(timing.size());
    long missed = 0, overruns = 0;
    for (std::size_t i = 0; i < timing.size(); ++i) {
      latency_us.push_back(static_cast<double>(timing[i].wake - release[i]) / 1e3);
      compute_us.push_back(static_cast<double>(timing[i].done - timing[i].wake) / 1e3);
      if (i > 0) {
        const std::int64_t actual = timing[i].wake - timing[i - 1].wake;
        const std::int64_t nominal = release[i] - release[i - 1];
        jitter_us.push_back(static_cast<double>(std::abs(actual - nominal)) / 1e3);
      }
      // A tick's deadline is the next tick's release.
      if (timing[i].wake > release[i + 1]) ++missed;
      if (timing[i].done > release[i + 1]) ++overruns;
    }
    const TimingDistribution latency = distribution(latency_us);
    const TimingDistribution jitter = distribution(jitter_us);
    const TimingDistribution compute = distribution(compute_us);
    std::array<std::array<long, 4>, 2> status_counts{};
    for (std::size_t i = 0; i < timing.size(); ++i) {
      for (std::size_t leg = 0; leg < 2; ++leg) {
        ++status_counts[leg][static_cast<std::size_t>(loop.statuses()[i][leg])];
      }
    }
    // The share of the second half's ticks with sigma outside the boundary layer: a leg that
    // slides stays inside it once it has reached it.
    std::array<double, 2> saturated_share{};
    const std::size_t half = timing.size() / 2;
    for (std::size_t i = half; i < timing.size(); ++i) {
      for (std::size_t leg = 0; leg < 2; ++leg) {
        if (loop.statuses()[i][leg] == ControllerStatus::saturated) saturated_share[leg] += 1.0;
      }
    }
    for (double& share : saturated_share) share /= static_cast<double>(timing.size() - half);
    const RunMetrics metrics = compute_metrics(loop.rows(), scenario.sync_tolerance);

    // loop.csv: one line per tick.
    std::string csv =
        "tick,t,release_us,wake_us,latency_us,period_us,compute_us,missed,overrun,status_m,status_s\n";
    csv.reserve(csv.size() + timing.size() * 120);
    for (std::size_t i = 0; i < timing.size(); ++i) {
      csv += std::to_string(i) + ',';
      append_number(csv, static_cast<double>(i) * period);
      csv += ',';
      append_number(csv, static_cast<double>(release[i]) / 1e3);
      csv += ',';
      append_number(csv, static_cast<double>(timing[i].wake) / 1e3);
      csv += ',';
      append_number(csv, latency_us[i]);
      csv += ',';
      if (i == 0) {
        csv += "nan";
      } else {
        append_number(csv, static_cast<double>(timing[i].wake - timing[i - 1].wake) / 1e3);
      }
      csv += ',';
      append_number(csv, compute_us[i]);
      csv += timing[i].wake > release[i + 1] ? ",1," : ",0,";
      csv += timing[i].done > release[i + 1] ? "1," : "0,";
      csv += std::to_string(static_cast<int>(loop.statuses()[i][0])) + ',' +
             std::to_string(static_cast<int>(loop.statuses()[i][1])) + '\n';
    }
    write_file_atomically(out / "loop.csv", csv);
    write_timeseries_files(out, loop.rows(), options.timeseries);

    std::ostringstream title;
    title << "legsync loop: scenario \"" << scenario.name << "\", " << options.rate << " Hz for "
          << options.duration << " s; SCHED_FIFO " << (fifo.granted ? "granted" : "not granted")
          << ", mlockall " << (locked.granted ? "granted" : "not granted");
    std::vector<fs::path> figures;
    if (options.figures) {
      figures.push_back(write_jitter_histogram(jitter_us, latency_us, title.str(), out / "loop_jitter.png",
                                               {"gnuplot", 1600, 700}));
    }

    LoopSummary summary;
    summary.name = scenario.name;
    summary.rate_hz = options.rate;
    summary.duration_s = options.duration;
    summary.ticks = n;
    summary.rows = loop.rows().size();
    summary.sync_mode = scenario.sync.mode;
    summary.delay_s = scenario.delay();
    summary.substeps = substeps;
    summary.steps = loop.statistics().accepted_steps;
    summary.rhs_evaluations = loop.statistics().rhs_evaluations;
    summary.priority = options.priority;
    summary.sched_fifo = fifo;
    summary.mlockall = locked;
    summary.period_jitter_us = jitter;
    summary.wake_latency_us = latency;
    summary.compute_us = compute;
    summary.missed_deadlines = missed;
    summary.overruns = overruns;
    summary.status_counts = status_counts;
    summary.saturated_share_second_half = saturated_share;
    summary.sync_tolerance = scenario.sync_tolerance;
    summary.metrics = metrics;
    summary.wall_time_s = wall_time_s;
    summary.warnings = warnings;
    // loop_summary.json last: its presence says the loop's results are complete.
    write_file_atomically(out / "loop_summary.json", format_loop_summary_json(summary));

    if (!options.quiet) {
      for (const std::string& w : warnings) std::cerr << "warning: " << w << "\n";
      std::cout << std::setprecision(4);
      std::cout << "legsync loop: " << scenario.name << " (" << to_string(scenario.sync.mode) << "), "
                << options.rate << " Hz for " << options.duration << " s = " << n << " ticks; plant: rk4, "
                << substeps << " substeps of " << 1e3 * period / substeps << " ms per tick\n";
      std::cout << "  SCHED_FIFO: " << fifo.detail << "\n";
      std::cout << "  mlockall: " << locked.detail << "\n";
      std::cout << "  period jitter |T - " << 1e3 * period << " ms|  " << format_us(jitter) << "\n";
      std::cout << "  wake-up latency          " << format_us(latency) << "\n";
      std::cout << "  compute per tick         " << format_us(compute) << "\n";
      std::cout << "  missed deadlines " << missed << " of " << n
                << " (ticks that started after the next tick's release), overruns " << overruns
                << " (ticks that ended after it)\n";
      std::cout << "  controller status: master " << status_counts[0][0] << " ok, " << status_counts[0][1]
                << " saturated, " << status_counts[0][2] + status_counts[0][3] << " non-finite; slave "
                << status_counts[1][0] << " ok, " << status_counts[1][1] << " saturated, "
                << status_counts[1][2] + status_counts[1][3] << " non-finite\n";
      for (std::size_t leg = 0; leg < 2; ++leg) {
        if (saturated_share[leg] <= 0.5) continue;
        std::cout
            << "  note: the " << (leg == 0 ? "master" : "slave")
            << "'s sigma was outside its boundary layer in " << std::setprecision(3)
            << 100.0 * saturated_share[leg]
            << " % of the second half's ticks: it is not sliding.\n"
               "        A sampled controller with a high gain over a thin layer (k / boundary_layer)\n"
               "        chatters at its gain limit when the rate is too low for it: try a higher --rate\n"
            << std::setprecision(4);
      }
      print_metrics(std::cout, scenario, metrics);
      std::cout << "  wrote " << (out / "loop.csv").string();
      for (const std::string_view file : timeseries_files(options.timeseries)) std::cout << ", " << file;
      std::cout << ", loop_summary.json";
      for (const fs::path& f : figures) std::cout << ", " << f.filename().string();
      std::cout << "\n";
    }
    return kExitOk;
  } catch (const std::invalid_argument& error) {
    std::cerr << "legsync loop: bad input: " << error.what() << "\n";
    return kExitBad;
  } catch (const std::exception& error) {
    std::cerr << "legsync loop: the run failed: " << error.what() << "\n";
  }
  remove_files(out, kLoopFiles);
  return kExitFailed;
}

}  // namespace legsync::cli
