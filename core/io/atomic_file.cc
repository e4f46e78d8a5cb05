#include "core/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace shoal::io {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void ThrowWriteError(const std::string& path, const std::string& reason) {
  throw FileError("cannot write '" + path + "': " + reason);
}

/// A value that differs between calls, threads and processes (with high probability).
std::uint64_t UniqueToken() {
  static std::atomic<std::uint64_t> counter{0};
  static const std::uint64_t seed = [] {
    std::random_device device;
    return (std::uint64_t{device()} << 32) ^ std::uint64_t{device()} ^
           static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  }();
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (counter.fetch_add(1) + 1);
  // splitmix64 finaliser: spreads consecutive counter values over all bits.
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Creates a new, previously non-existent temporary file next to `target`.
/// @returns the open file; `temp_path` receives its name.
std::FILE* CreateTempFile(const fs::path& target, fs::path& temp_path) {
  constexpr int kAttempts = 16;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    char suffix[32];
    std::snprintf(suffix, sizeof suffix, ".tmp-%016llx",
                  static_cast<unsigned long long>(UniqueToken()));
    temp_path = target.parent_path() / ("." + target.filename().string() + suffix);
    // "x" = exclusive creation (C11 / C++17): never reuse someone else's file.
    if (std::FILE* file = std::fopen(temp_path.string().c_str(), "wbx")) return file;
    if (errno != EEXIST) return nullptr;
  }
  errno = EEXIST;
  return nullptr;
}

}  // namespace

AtomicFileWriter::AtomicFileWriter(std::string path) : path_(std::move(path)) {
  const fs::path target(path_);
  if (!target.has_filename()) ThrowWriteError(path_, "path does not name a file");

  std::error_code ec;
  if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) ThrowWriteError(path_, "cannot create parent folder: " + ec.message());
  }

  fs::path temp_path;
  file_ = CreateTempFile(target, temp_path);
  if (file_ == nullptr) {
    ThrowWriteError(path_, "cannot create temporary file: " + std::string(std::strerror(errno)));
  }
  temp_path_ = temp_path.string();
}

AtomicFileWriter::~AtomicFileWriter() {
  if (file_ == nullptr) return;
  std::fclose(file_);
  std::error_code ignored;
  fs::remove(temp_path_, ignored);
}

void AtomicFileWriter::Fail(int err, const std::string& what) {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  std::error_code ignored;
  fs::remove(temp_path_, ignored);
  ThrowWriteError(path_, err != 0 ? std::strerror(err) : what);
}

void AtomicFileWriter::Append(std::string_view bytes) {
  if (file_ == nullptr) ThrowWriteError(path_, "the file was already committed");
  errno = 0;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    Fail(errno, "write failed");
}

void AtomicFileWriter::Commit() {
  if (file_ == nullptr) ThrowWriteError(path_, "the file was already committed");
  errno = 0;
  if (std::fflush(file_) != 0) Fail(errno, "write failed");
  errno = 0;
  const bool closed = std::fclose(file_) == 0;
  const int close_errno = errno;
  file_ = nullptr;
  std::error_code ec;
  if (!closed) {
    fs::remove(temp_path_, ec);
    ThrowWriteError(path_, close_errno != 0 ? std::strerror(close_errno) : "write failed");
  }
  fs::rename(temp_path_, path_, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temp_path_, ignored);
    ThrowWriteError(path_, "cannot rename temporary file into place: " + ec.message());
  }
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  AtomicFileWriter file(path);
  file.Append(content);
  file.Commit();
}

std::string ReadFileLimited(const std::string& path, const std::string& what,
                            std::size_t max_bytes) {
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw FileError(path + ": cannot read the " + what + ": it is a directory, not a file");
  // Opened without blocking (a FIFO with no writer would block forever), then only a regular
  // file or a character device (/dev/zero, a terminal) is read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    throw FileError(path + ": cannot read the " + what + " (" + std::strerror(errno) + ")");
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !(S_ISREG(info.st_mode) || S_ISCHR(info.st_mode))) {
    ::close(fd);
    throw FileError(path + ": cannot read the " + what + ": not a regular file");
  }
  // Blocking reads from here on (a character device that has no data yet waits, as cat does).
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  std::FILE* f = ::fdopen(fd, "rb");
  if (f == nullptr) {
    ::close(fd);
    throw FileError(path + ": cannot read the " + what + " (" + std::strerror(errno) + ")");
  }
  std::string out;
  char buffer[1 << 16];
  for (;;) {
    const std::size_t n = std::fread(buffer, 1, sizeof buffer, f);
    if (n > 0) {
      if (out.size() + n > max_bytes) {
        std::fclose(f);
        throw FileError(path + ": cannot read the " + what + ": larger than " +
                        std::to_string(max_bytes >> 20) + " MiB (counted as it was read)");
      }
      out.append(buffer, n);
    }
    if (n < sizeof buffer) {
      const bool failed = std::ferror(f) != 0;
      std::fclose(f);
      if (failed) throw FileError(path + ": cannot read the " + what + ": read error");
      return out;
    }
  }
}

void RequireWritableFolder(const std::string& folder, const std::string& option) {
  if (folder.empty())
    throw FileError(option + " = '': must name a folder (leave the option out for the default)");
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec)
    throw FileError(option + " = " + folder + ": cannot create the folder (" + ec.message() + ")");
  if (!fs::is_directory(folder, ec)) throw FileError(option + " = " + folder + ": is not a folder");
  const fs::path probe = fs::path(folder) / (".write-probe-" + std::to_string(UniqueToken()));
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (f == nullptr)
    throw FileError(option + " = " + folder + ": cannot write there (" + std::strerror(errno) +
                    ")");
  std::fclose(f);
  fs::remove(probe, ec);
}

}  // namespace shoal::io
