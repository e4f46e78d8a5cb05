#include "core/io/output_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>
#include <vector>

#include "core/io/atomic_file.h"

namespace shoal::io {
namespace {

namespace fs = std::filesystem;

constexpr const char* kManifest = ".shoal-files";

// ---- The signal path: async-signal-safe system calls only ---------------------------------

constexpr int kSlots = 16;
constexpr std::size_t kPathBytes = 4096;
std::array<std::atomic<int>, kSlots> g_slot_state{};  // 0 free, 1 being filled, 2 active
std::array<std::array<char, kPathBytes>, kSlots> g_slot_path{};

bool IsDotOrDotDot(const char* name) {
  return name[0] == '.' && (name[1] == '\0' || (name[1] == '.' && name[2] == '\0'));
}

// The Linux getdents64 record (linux_dirent64).
struct DirentRecord {
  std::uint64_t ino;
  std::int64_t off;
  unsigned short reclen;
  unsigned char type;
  char name[1];
};

// Removes `name` (relative to dirfd, or absolute) and, if it is a folder, everything in it.
// open/openat, getdents64, unlinkat and close only: callable from a signal handler.
void RemoveTreeAt(int dirfd, const char* name, int depth) {
  if (::unlinkat(dirfd, name, 0) == 0 || (errno != EISDIR && errno != EPERM)) return;
  if (depth > 32) return;
  const int fd = ::openat(dirfd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  alignas(8) char buffer[4096];
  for (;;) {
    const long n = ::syscall(SYS_getdents64, fd, buffer, sizeof buffer);
    if (n <= 0) break;
    for (long at = 0; at < n;) {
      const auto* record = reinterpret_cast<const DirentRecord*>(buffer + at);  // NOLINT(cppcoreguidelines-pro-type-reinterpret-cast)
      at += record->reclen;
      if (!IsDotOrDotDot(record->name)) RemoveTreeAt(fd, record->name, depth + 1);
    }
  }
  ::close(fd);
  ::unlinkat(dirfd, name, AT_REMOVEDIR);
}

extern "C" void OnTerminatingSignal(int signal) {
  const int saved = errno;
  for (int i = 0; i < kSlots; ++i) {
    if (g_slot_state[i].load(std::memory_order_acquire) == 2) RemoveTreeAt(AT_FDCWD, g_slot_path[i].data(), 0);
  }
  errno = saved;
  struct sigaction action {};
  action.sa_handler = SIG_DFL;
  sigemptyset(&action.sa_mask);
  ::sigaction(signal, &action, nullptr);
  ::raise(signal);  // delivered with the default action when this handler returns
}

void InstallHandlersOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction current {};
      if (::sigaction(signal, nullptr, &current) != 0 || current.sa_handler != SIG_DFL) continue;  // SIG_IGN stays
      struct sigaction action {};
      action.sa_handler = OnTerminatingSignal;
      sigemptyset(&action.sa_mask);
      ::sigaction(signal, &action, nullptr);
    }
  });
}

int Register(const std::string& absolute) {
  if (absolute.size() >= kPathBytes) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!g_slot_state[i].compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_slot_path[i].data(), absolute.c_str(), absolute.size() + 1);
    g_slot_state[i].store(2, std::memory_order_release);
    return i;
  }
  return -1;  // more than kSlots open folders: this one is cleaned by the next run only
}

void Unregister(int slot) {
  if (slot >= 0) g_slot_state[slot].store(0, std::memory_order_release);
}

// ---- The ordinary path ---------------------------------------------------------------------

std::string Hex(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}

std::uint64_t Token() {
  std::uint64_t v = 0;
  std::ifstream urandom("/dev/urandom", std::ios::binary);
  urandom.read(reinterpret_cast<char*>(&v), sizeof v);  // NOLINT(cppcoreguidelines-pro-type-reinterpret-cast)
  return v ^ (static_cast<std::uint64_t>(::getpid()) << 32);
}

bool StartsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// ".<name><suffix>": the hidden siblings of a folder (lock, staging, old). Appended, not built
// with operator+ (GCC 12 warns falsely, -Wrestrict, on "." + name + suffix).
std::string Sibling(const std::string& name, const std::string& suffix) {
  std::string s;
  s.reserve(1 + name.size() + suffix.size());
  s += '.';
  s += name;
  s += suffix;
  return s;
}

// Temporaries of shoal runs (this rule's and earlier versions'): never carried over.
bool IsTemporary(const std::string& name) {
  return !name.empty() && name[0] == '.' &&
         (name.find(".tmp-") != std::string::npos || name.find(".staging-") != std::string::npos ||
          name.find(".old-") != std::string::npos || StartsWith(name, ".write-probe-"));
}

[[noreturn]] void Fail(const std::string& option, const std::string& folder, const std::string& what) {
  throw FileError(option + " = " + folder + ": " + what);
}

// Hard links of `from` (a file, a symbolic link or a folder, recursively) at `to`.
void LinkTree(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(from, ec);
  if (ec) throw std::system_error(ec);
  if (fs::is_symlink(status)) {
    fs::copy_symlink(from, to);
  } else if (fs::is_directory(status)) {
    fs::create_directory(to);
    fs::permissions(to, status.permissions());
    for (const fs::directory_entry& e : fs::directory_iterator(from)) LinkTree(e.path(), to / e.path().filename());
  } else {
    fs::create_hard_link(from, to);
  }
}

std::set<std::string> ReadManifest(const fs::path& folder, bool* found) {
  std::set<std::string> names;
  std::ifstream in(folder / kManifest);
  *found = static_cast<bool>(in);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) names.insert(line);
  }
  return names;
}

}  // namespace

FolderLock::FolderLock(const std::string& folder, const std::string& option, const std::string& shown) {
  const std::string& named = shown.empty() ? folder : shown;
  std::error_code ec;
  fs::path path = fs::absolute(folder, ec).lexically_normal();
  if (!path.has_filename()) path = path.parent_path();
  if (ec || path.filename().empty()) Fail(option, named, "must name a folder below /");
  const fs::path parent = path.parent_path();
  fs::create_directories(parent, ec);
  if (ec) Fail(option, named, "cannot create the folder " + parent.string() + " (" + ec.message() + ")");
  const fs::path lock = parent / Sibling(path.filename().string(), ".lock");
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) Fail(option, named, "cannot write in " + parent.string() + " (" + std::strerror(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char pid[32] = {};
    const ssize_t n = ::pread(fd_, pid, sizeof pid - 1, 0);
    Release();
    if (err == EWOULDBLOCK) {
      const std::string holder = n > 0 ? " (process " + std::string(pid, static_cast<std::size_t>(n)) + ")" : "";
      Fail(option, named, "another shoal run is writing this folder" + holder + ": wait for it to end or choose another folder");
    }
    Fail(option, named, "cannot lock " + lock.string() + " (" + std::strerror(err) + ")");
  }
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t written = ::pwrite(fd_, pid.data(), pid.size(), 0);
  }
}

FolderLock::~FolderLock() { Release(); }

void FolderLock::Release() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

OutputFolder::OutputFolder(std::string target, std::string option) : target_(std::move(target)), option_(std::move(option)) {
  if (target_.empty()) Fail(option_, "''", "must name a folder (leave the option out for the default)");
  std::error_code ec;
  fs::path path = fs::absolute(target_, ec).lexically_normal();
  if (!path.has_filename()) path = path.parent_path();  // "out/S1/"
  const bool followed = fs::is_symlink(fs::symlink_status(path, ec));  // ec: set when missing
  ec.clear();
  if (followed) path = fs::canonical(path, ec);
  if (ec || path.filename().empty() || path == path.root_path()) Fail(option_, target_, "must name a folder below /");
  const fs::path cwd = fs::weakly_canonical(fs::current_path(ec), ec);
  const fs::path canonical = fs::weakly_canonical(path, ec);
  if (!ec) {
    const auto [end, rest] = std::mismatch(canonical.begin(), canonical.end(), cwd.begin(), cwd.end());
    if (end == canonical.end()) Fail(option_, target_, "is the working folder or contains it: name a folder below it");
  }
  if (fs::exists(path, ec) && !fs::is_directory(path, ec)) Fail(option_, target_, "is not a folder");
  const fs::path parent = path.parent_path();
  fs::create_directories(parent, ec);
  if (ec) Fail(option_, target_, "cannot create the folder " + parent.string() + " (" + ec.message() + ")");
  const std::string name = path.filename().string();
  resolved_ = path.string();

  lock_ = std::make_unique<FolderLock>(path.string(), option_, target_);

  // Holding the lock, every staging or old folder of this target is a killed run's.
  for (const fs::directory_entry& e : fs::directory_iterator(parent, ec)) {
    const std::string entry = e.path().filename().string();
    if (StartsWith(entry, Sibling(name, ".staging-")) || StartsWith(entry, Sibling(name, ".old-"))) {
      std::error_code ignored;
      fs::remove_all(e.path(), ignored);
    }
  }

  InstallHandlersOnce();
  const fs::path given_parent = fs::path(target_).lexically_normal().has_filename()
                                    ? fs::path(target_).lexically_normal().parent_path()
                                    : fs::path(target_).lexically_normal().parent_path().parent_path();
  for (int attempt = 0; attempt < 8; ++attempt) {
    const std::string staged = Sibling(name, ".staging-" + Hex(Token() + static_cast<std::uint64_t>(attempt)));
    if (fs::create_directory(parent / staged, ec) && !ec) {
      staging_ = (followed ? parent / staged : given_parent / staged).string();
      slot_ = Register((parent / staged).string());
      return;
    }
  }
  const std::string reason = ec ? ec.message() : "exists";
  lock_.reset();
  Fail(option_, target_, "cannot create a staging folder in " + parent.string() + " (" + reason + ")");
}

OutputFolder::~OutputFolder() {
  if (!committed_ && !staging_.empty()) {
    Unregister(slot_);
    std::error_code ignored;
    fs::remove_all(staging_, ignored);
  }
}

std::string OutputFolder::Final(const std::string& path) const {
  if (!StartsWith(path, staging_)) return path;
  const std::string rest = path.substr(staging_.size());
  if (!rest.empty() && rest[0] != '/') return path;
  return target_ + rest;
}

void OutputFolder::Commit() {
  if (committed_) return;
  const fs::path staged(staging_);
  const fs::path path(resolved_);

  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(staged)) {
    const std::string n = e.path().filename().string();
    if (n != kManifest) names.push_back(n);
  }
  std::sort(names.begin(), names.end());
  std::ostringstream manifest;
  for (const std::string& n : names) manifest << n << "\n";
  WriteFileAtomically((staged / kManifest).string(), manifest.str());

  std::error_code ec;
  if (!fs::is_directory(path, ec)) {
    if (fs::exists(path, ec)) Fail(option_, target_, "is not a folder");
    if (::rename(staged.c_str(), path.c_str()) != 0) {
      Fail(option_, target_, std::string("cannot move the staging folder into place (") + std::strerror(errno) + ")");
    }
  } else {
    bool has_manifest = false;
    const std::set<std::string> written_before = ReadManifest(path, &has_manifest);
    for (const fs::directory_entry& e : fs::directory_iterator(path)) {
      const std::string n = e.path().filename().string();
      if (n == kManifest || IsTemporary(n) || written_before.count(n) != 0) continue;
      if (fs::exists(fs::symlink_status(staged / n))) continue;  // replaced by this run
      try {
        LinkTree(e.path(), staged / n);
      } catch (const std::exception& error) {
        Fail(option_, target_, "cannot keep " + e.path().string() + " in the new folder (" + error.what() + ")");
      }
    }
    if (::renameat2(AT_FDCWD, staged.c_str(), AT_FDCWD, path.c_str(), RENAME_EXCHANGE) != 0) {
      // A file system without RENAME_EXCHANGE: two renames, the target missing in between.
      const fs::path old = path.parent_path() / Sibling(path.filename().string(), ".old-" + Hex(Token()));
      if (::rename(path.c_str(), old.c_str()) != 0) {
        Fail(option_, target_, std::string("cannot move the old folder aside (") + std::strerror(errno) + ")");
      }
      if (::rename(staged.c_str(), path.c_str()) != 0) {
        const int err = errno;
        ::rename(old.c_str(), path.c_str());
        Fail(option_, target_, std::string("cannot move the staging folder into place (") + std::strerror(err) + ")");
      }
      fs::remove_all(old, ec);
    }
    // After the exchange the staging name holds the old tree; the signal handler may still
    // remove it, which is what is wanted.
  }
  committed_ = true;
  std::error_code ignored;
  fs::remove_all(staged, ignored);
  Unregister(slot_);
  lock_.reset();
}

}  // namespace shoal::io
