// Running the legsync command line (LEGSYNC_CLI, a compile definition) from a test: its exit
// status and output, and small file helpers, shared by the CLI test files.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace legsync::cli_test {

struct CliResult {
  int status = -1;     ///< the exit status (WEXITSTATUS), -1 if it did not exit normally
  std::string output;  ///< stdout and stderr, interleaved
};

/// `s` in single quotes for the shell.
inline std::string quote(const std::string& s) {
  std::string quoted = "'";
  for (char c : s) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}
inline std::string quote(const std::filesystem::path& p) { return quote(p.string()); }

/// Runs `legsync ARGS` (ARGS already quoted as needed) and captures its output.
inline CliResult legsync(const std::string& args, bool with_stderr = true) {
  const std::string command = quote(std::string(LEGSYNC_CLI)) + " " + args + (with_stderr ? " 2>&1" : "");
  CliResult result;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    ADD_FAILURE() << "cannot run " << command;
    return result;
  }
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) result.output.append(buffer, n);
  const int raw = ::pclose(pipe);
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return result;
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace legsync::cli_test

#define EXPECT_CONTAINS(text, part) \
  EXPECT_TRUE(::legsync::cli_test::contains(text, part)) << "missing \"" << (part) << "\" in:\n" << (text)
