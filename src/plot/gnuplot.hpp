// Driving gnuplot from the program (Debian's gnuplot-nox): the data go to temporary files, a
// script to gnuplot, the PNG to a temporary name renamed once complete. Shared by the paper's
// figures (figures.cpp), the loop's jitter histogram (jitter_histogram.cpp), the sensitivity
// figure and the sweep's figures; internal to the library, not installed.
#pragma once

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "legsync/io/atomic_file.hpp"
#include "legsync/plot/figures.hpp"

namespace legsync::plot_detail {

// gnuplot's messages rarely exceed this; a runaway log must not flood the exception.
inline constexpr std::size_t kMaxLogCharacters = 4000;

inline constexpr const char* kGnuplotMissingHint =
    "install gnuplot-nox (apt-get install gnuplot-nox) or run with --no-figures";

/// Shortest round-trip text of a number (locale-independent); "?" (gnuplot's missing-data
/// marker, set in every script) for a non-finite one so no NaN reaches a data file.
std::string number(double value);

/// A gnuplot single-quoted string literal: quotes doubled (gnuplot's escape), control
/// characters (a newline would end the command) replaced by spaces.
std::string gnuplot_string(std::string_view text);

std::string gnuplot_path(const std::filesystem::path& path);

/// The head every script starts with: UTF-8 text, the pngcairo terminal at `width` x `height`
/// pixels with a sans font of `font_points` (and a line width scale, when given), `png` as the
/// output, and '?' as the missing-data marker (what number() writes for a non-finite value).
std::string script_head(int width, int height, int font_points, const std::filesystem::path& png,
                        std::optional<double> line_width = std::nullopt);

/// A private directory for the data and scripts, removed with everything in it on scope exit
/// (so also when drawing throws).
class TemporaryDirectory {
 public:
  TemporaryDirectory() {
    std::error_code error;
    const std::filesystem::path base = std::filesystem::temp_directory_path(error);
    if (error) throw FigureError("cannot find a temporary directory: " + error.message());
    std::string pattern = (base / "legsync-figures-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw FigureError("cannot create a temporary directory in " + base.string() + ": " +
                        std::strerror(errno));
    }
    path_ = pattern;
  }
  ~TemporaryDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  /// Writes `text` to the file `name` in the directory (FigureError on failure) and returns
  /// its path as a gnuplot string, ready for a plot command.
  [[nodiscard]] std::string data_file(const char* name, const std::string& text) const;

 private:
  std::filesystem::path path_;
};

/// PNGs drawn to temporary names in the output directory: renamed to their final names by
/// commit_all(), removed on scope exit otherwise (so a failed run leaves no figure behind).
class PendingFigures {
 public:
  PendingFigures() = default;
  PendingFigures(const PendingFigures&) = delete;
  PendingFigures& operator=(const PendingFigures&) = delete;
  ~PendingFigures() {
    for (const auto& [temporary, final_path] : figures_) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
    }
  }

  /// The temporary name to draw `final_path` to.
  std::filesystem::path add(const std::filesystem::path& final_path) {
    figures_.emplace_back(temporary_path_for(final_path), final_path);
    return figures_.back().first;
  }

  std::vector<std::filesystem::path> commit_all() {
    std::vector<std::filesystem::path> written;
    for (const auto& [temporary, final_path] : figures_) {
      try {
        commit_file(temporary, final_path);
      } catch (const OutputError& error) {
        throw FigureError(error.what());
      }
      written.push_back(final_path);
    }
    figures_.clear();
    return written;
  }

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> figures_;
};

/// Writes a temporary data or script file (FigureError on failure).
void write_text_file(const std::filesystem::path& path, const std::string& content);

/// gnuplot's log, trimmed to its last kMaxLogCharacters.
std::string read_log(const std::filesystem::path& path);

struct ProcessOutcome {
  int spawn_error = 0;  // errno of posix_spawnp, 0 when gnuplot started
  int wait_status = 0;
};

/// Runs `program` with `arguments`, stdin from /dev/null, stdout and stderr to `log` (or
/// /dev/null), and waits for it. No shell: paths need no quoting.
ProcessOutcome run_program(const std::string& program, const std::vector<std::string>& arguments,
                           const std::filesystem::path& log);

/// Runs options.gnuplot on `script` (written to `work`), which draws `png`; FigureError, with
/// gnuplot's messages and a hint, when it cannot be run, fails or writes nothing.
void draw(const FigureOptions& options, const std::string& script, const std::string& figure_name,
          const std::filesystem::path& png, const std::filesystem::path& work);

}  // namespace legsync::plot_detail
