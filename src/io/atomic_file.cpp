#include "legsync/io/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace legsync {
namespace {

void write_parts_atomically(const std::filesystem::path& path, std::span<const std::string_view> parts) {
  const std::filesystem::path temporary = temporary_path_for(path);
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (file == nullptr) {
    throw OutputError("cannot write " + path.string() + ": " + std::strerror(errno));
  }
  std::size_t total = 0, written = 0;
  int write_errno = 0;
  for (std::string_view part : parts) {
    total += part.size();
    const std::size_t n = std::fwrite(part.data(), 1, part.size(), file);
    written += n;
    if (n != part.size()) {
      write_errno = errno;
      break;
    }
  }
  // No fsync: a crash may lose a file, but the rename still never shows a partial one, and
  // a full disk is reported by the writes themselves (space is reserved when written). A
  // sweep writes thousands of files; an fsync each would cost more than their runs.
  const bool flushed = std::fflush(file) == 0;
  const int flush_errno = errno;
  const bool closed = std::fclose(file) == 0;
  if (written != total || !flushed || !closed) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    const int reason = written != total ? write_errno : flush_errno;
    throw OutputError("cannot write " + path.string() + ": " + std::strerror(reason) + " (" +
                      std::to_string(written) + " of " + std::to_string(total) +
                      " bytes written; nothing was left behind)");
  }
  commit_file(temporary, path);
}

}  // namespace

std::filesystem::path temporary_path_for(const std::filesystem::path& path) {
  std::filesystem::path temporary = path;
  temporary += ".tmp-" + std::to_string(::getpid());
  return temporary;
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  const std::string_view parts[] = {content};
  write_parts_atomically(path, parts);
}

void write_file_atomically(const std::filesystem::path& path, std::span<const std::string> parts) {
  std::vector<std::string_view> views(parts.begin(), parts.end());
  write_parts_atomically(path, views);
}

void commit_file(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::error_code error;
  std::filesystem::rename(from, to, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(from, ignored);
    throw OutputError("cannot create " + to.string() + ": " + error.message());
  }
}

}  // namespace legsync
