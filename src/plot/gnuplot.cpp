#include "gnuplot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>

extern char** environ;  // NOLINT: POSIX, handed to the spawned gnuplot unchanged

namespace legsync::plot_detail {

/// Shortest round-trip text of a number (locale-independent); "?" (gnuplot's missing-data
/// marker, set in every script) for a non-finite one so no NaN reaches a data file.
std::string number(double value) {
  if (!std::isfinite(value)) return "?";
  std::array<char, 32> buffer{};
  const auto [end, error] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  if (error != std::errc()) return "?";
  return std::string(buffer.data(), end);
}

/// A gnuplot single-quoted string literal: quotes doubled (gnuplot's escape), control
/// characters (a newline would end the command) replaced by spaces.
std::string gnuplot_string(std::string_view text) {
  std::string literal = "'";
  for (const char c : text) {
    if (c == '\'') {
      literal += "''";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      literal += ' ';
    } else {
      literal += c;
    }
  }
  literal += '\'';
  return literal;
}

std::string gnuplot_path(const std::filesystem::path& path) { return gnuplot_string(path.string()); }

std::string script_head(int width, int height, int font_points, const std::filesystem::path& png,
                        std::optional<double> line_width) {
  std::string head = "set encoding utf8\nset terminal pngcairo enhanced size " + std::to_string(width) + "," +
                     std::to_string(height) + " font 'sans," + std::to_string(font_points) + "'";
  if (line_width) head += " linewidth " + number(*line_width);
  head += "\nset output " + gnuplot_path(png) + "\nset datafile missing '?'\n";
  return head;
}

std::string TemporaryDirectory::data_file(const char* name, const std::string& text) const {
  const std::filesystem::path file = path_ / name;
  write_text_file(file, text);
  return gnuplot_path(file);
}

void write_text_file(const std::filesystem::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.close();
  if (!out) throw FigureError("cannot write the temporary file " + path.string());
}

std::string read_log(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  if (text.size() > kMaxLogCharacters) text = "..." + text.substr(text.size() - kMaxLogCharacters);
  return text;
}

// ---------------------------------------------------------------------------------------
// Running gnuplot.

/// Runs `program` with `arguments`, stdin from /dev/null, stdout and stderr to `log` (or
/// /dev/null), and waits for it. No shell: paths need no quoting.
ProcessOutcome run_program(const std::string& program, const std::vector<std::string>& arguments,
                           const std::filesystem::path& log) {
  ProcessOutcome outcome;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  const std::string log_name = log.empty() ? std::string("/dev/null") : log.string();
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_name.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0600);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<std::string> argument_storage = {program};
  argument_storage.insert(argument_storage.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& argument : argument_storage) argv.push_back(argument.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  outcome.spawn_error = posix_spawnp(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (outcome.spawn_error != 0) return outcome;
  while (::waitpid(pid, &outcome.wait_status, 0) < 0) {
    if (errno != EINTR) {
      outcome.spawn_error = errno;
      return outcome;
    }
  }
  return outcome;
}

void draw(const FigureOptions& options, const std::string& script, const std::string& figure_name,
          const std::filesystem::path& png, const std::filesystem::path& work) {
  const std::string stem = std::filesystem::path(figure_name).stem().string();
  const std::filesystem::path script_path = work / (stem + ".gp");
  const std::filesystem::path log_path = work / (stem + ".log");
  write_text_file(script_path, script);
  // Creating the file first turns an unwritable directory into a plain message rather
  // than gnuplot's.
  {
    std::ofstream probe(png, std::ios::binary);
    if (!probe) {
      throw FigureError("cannot write " + figure_name + " in " + png.parent_path().string() + ": " +
                        std::strerror(errno));
    }
  }
  const ProcessOutcome outcome = run_program(options.gnuplot, {script_path.string()}, log_path);
  if (outcome.spawn_error == ENOENT) {
    throw FigureError("gnuplot not found (\"" + options.gnuplot + "\"): " + kGnuplotMissingHint);
  }
  if (outcome.spawn_error != 0) {
    throw FigureError("cannot run gnuplot (\"" + options.gnuplot +
                      "\"): " + std::strerror(outcome.spawn_error) + "; " + kGnuplotMissingHint);
  }
  const int status = outcome.wait_status;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                              : "signal " + std::to_string(WTERMSIG(status));
    std::string message = "gnuplot failed drawing " + figure_name + " (" + how + ")";
    const std::string log = read_log(log_path);
    if (!log.empty()) message += ":\n" + log;
    if (log.find("terminal") != std::string::npos) {
      message += "\n(gnuplot needs the pngcairo terminal: install gnuplot-nox)";
    }
    throw FigureError(message);
  }
  std::error_code error;
  const auto size = std::filesystem::file_size(png, error);
  if (error || size == 0) {
    throw FigureError("gnuplot reported success but wrote no " + figure_name + " (" + png.string() + ")");
  }
}

}  // namespace legsync::plot_detail
