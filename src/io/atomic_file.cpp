#include "legsync/io/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

namespace legsync {

std::filesystem::path temporary_path_for(const std::filesystem::path& path) {
  std::filesystem::path temporary = path;
  temporary += ".tmp-" + std::to_string(::getpid());
  return temporary;
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  const std::filesystem::path temporary = temporary_path_for(path);
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (file == nullptr) {
    throw OutputError("cannot write " + path.string() + ": " + std::strerror(errno));
  }
  const std::size_t written = std::fwrite(content.data(), 1, content.size(), file);
  const int write_errno = errno;
  const bool flushed = std::fflush(file) == 0 && ::fsync(::fileno(file)) == 0;
  const int flush_errno = errno;
  const bool closed = std::fclose(file) == 0;
  if (written != content.size() || !flushed || !closed) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    const int reason = written != content.size() ? write_errno : flush_errno;
    throw OutputError("cannot write " + path.string() + ": " + std::strerror(reason) + " (" +
                      std::to_string(written) + " of " + std::to_string(content.size()) +
                      " bytes written; nothing was left behind)");
  }
  commit_file(temporary, path);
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
