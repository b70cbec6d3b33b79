// Output files that appear complete or not at all.
#pragma once

#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace legsync {

/// An output file could not be written (unwritable folder, disk full, ...).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A temporary name beside `path` (same folder, so a rename is atomic), unique per process.
[[nodiscard]] std::filesystem::path temporary_path_for(const std::filesystem::path& path);

/// Writes `content` to a temporary file beside `path`, checks every byte reached the disk's
/// page cache (a full disk is an error, not a truncated file), and renames it over `path`.
/// Throws OutputError naming the file and the reason; leaves no temporary behind.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);
/// The same for content in parts, written one after the other (no joined copy).
void write_file_atomically(const std::filesystem::path& path, std::span<const std::string> parts);

/// Renames `from` over `to`, throwing OutputError on failure (and removing `from`).
void commit_file(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace legsync
