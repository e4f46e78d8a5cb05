#include "core/io/output_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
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
      // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast)
      const auto* record = reinterpret_cast<const DirentRecord*>(buffer + at);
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
    // 2: a run's staging folder; 3: being renamed into place (another thread may take the
    // signal while the committing thread holds it back), left alone.
    if (g_slot_state[i].load(std::memory_order_acquire) == 2)
      RemoveTreeAt(AT_FDCWD, g_slot_path[i].data(), 0);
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
      if (::sigaction(signal, nullptr, &current) != 0 || current.sa_handler != SIG_DFL)
        continue;  // SIG_IGN stays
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

void MarkCommitting(int slot) {
  if (slot >= 0) g_slot_state[slot].store(3, std::memory_order_release);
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
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast)
  urandom.read(reinterpret_cast<char*>(&v), sizeof v);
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

// `name` is ".<x><marker><16 hex digits>" (a shoal temporary of this rule or earlier versions).
bool EndsWithToken(const std::string& name, const std::string& marker) {
  const std::size_t at = name.rfind(marker);
  if (at == std::string::npos || at < 2 || name.size() != at + marker.size() + 16) return false;
  return std::all_of(name.begin() + static_cast<std::ptrdiff_t>(at + marker.size()), name.end(),
                     [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; });
}

// A `.<x>.old-<hex>` whose `<x>` is missing: what a kill between a nested run's two renames
// left, the only copy of `<x>` (the nested run's next start puts it back).
bool IsOrphanedOld(const fs::path& folder, const std::string& name);

// Temporaries of shoal runs: never carried over. Exactly shoal's patterns, so a user's
// ".notes.old-2023" is kept.
bool IsTemporary(const std::string& name) {
  if (name.empty() || name[0] != '.') return false;
  if (EndsWithToken(name, ".tmp-") || EndsWithToken(name, ".staging-") ||
      EndsWithToken(name, ".old-"))
    return true;
  return StartsWith(name, ".write-probe-") &&
         std::all_of(name.begin() + 13, name.end(),
                     [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; });
}

bool IsOrphanedOld(const fs::path& folder, const std::string& name) {
  const std::size_t at = name.rfind(".old-");
  if (at == std::string::npos || at < 2 || !EndsWithToken(name, ".old-")) return false;
  std::error_code ec;
  return !fs::exists(fs::symlink_status(folder / name.substr(1, at - 1), ec));
}

[[noreturn]] void Fail(const std::string& option, const std::string& folder,
                       const std::string& what) {
  throw FileError(option + " = " + folder + ": " + what);
}

// The target as one absolute path: symbolic links followed (the final one included, so the
// folder a link points to is replaced and the link stays), ".." resolved as the kernel would.
fs::path Resolve(const std::string& target, const std::string& option) {
  std::error_code ec;
  fs::path path = fs::weakly_canonical(fs::absolute(target, ec), ec);
  if (!ec && !path.has_filename()) path = path.parent_path();  // "out/S1/"
  if (ec || path.filename().empty() || path == path.root_path())
    Fail(option, target, "must name a folder below /");
  std::error_code link_ec;
  if (fs::is_symlink(fs::symlink_status(path, link_ec)) && !fs::exists(path, link_ec)) {
    Fail(option, target,
         "is a symbolic link to nothing: make the folder it names, or name another");
  }
  return path;
}

// Hard links of `from` (a file, a symbolic link or a folder, recursively) at `to`; a folder's
// permissions are set after it is filled (a read-only folder can then be carried over).
void LinkTree(const fs::path& from, const fs::path& to) {
  const fs::file_status status = fs::symlink_status(from);
  if (fs::is_symlink(status)) {
    fs::copy_symlink(from, to);
  } else if (fs::is_directory(status)) {
    fs::create_directory(to);
    for (const fs::directory_entry& e : fs::directory_iterator(from)) {
      const std::string n = e.path().filename().string();
      if (IsTemporary(n) && !IsOrphanedOld(from, n)) continue;  // a nested run's, or a killed one's
      LinkTree(e.path(), to / n);
    }
    fs::permissions(to, status.permissions());
  } else {
    fs::create_hard_link(from, to);
  }
}

// `.shoal-files`: one "<writer>\t<name>" line per top-level entry a shoal command wrote.
using Manifest = std::vector<std::pair<std::string, std::string>>;

Manifest ReadManifest(const fs::path& folder) {
  Manifest entries;
  std::ifstream in(folder / kManifest);
  for (std::string line; std::getline(in, line);) {
    const std::size_t tab = line.find('\t');
    if (line.empty()) continue;
    if (tab == std::string::npos) {
      entries.emplace_back("", line);
    } else {
      entries.emplace_back(line.substr(0, tab), line.substr(tab + 1));
    }
  }
  return entries;
}

// SIGINT, SIGTERM and SIGHUP held back while a folder is renamed: the handler would otherwise
// remove a staging folder that is the only copy of the new output, between two renames.
class SignalsHeld {
 public:
  SignalsHeld() {
    sigset_t set;
    sigemptyset(&set);
    for (const int signal : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, signal);
    ::pthread_sigmask(SIG_BLOCK, &set, &previous_);
  }
  ~SignalsHeld() { ::pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  SignalsHeld(const SignalsHeld&) = delete;
  SignalsHeld& operator=(const SignalsHeld&) = delete;

 private:
  sigset_t previous_{};
};

// Locks of the output folders nested in `folder` (out/S1/tune in out/S1): held while `folder` is
// replaced, so a run writing one of them is not swapped away under it.
std::vector<std::unique_ptr<FolderLock>> LockNested(const fs::path& folder,
                                                    const std::string& option,
                                                    const std::string& shown) {
  std::vector<std::unique_ptr<FolderLock>> locks;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() < 7 || n[0] != '.' || n.compare(n.size() - 5, 5, ".lock") != 0) continue;
    const std::string nested = n.substr(1, n.size() - 6);
    if (nested.empty() || nested == "." || nested == ".." || nested.find('/') != std::string::npos)
      continue;
    // A shoal lock: of a folder that is there, or of one a run is staging for the first time.
    std::error_code is_dir;
    bool staging = false;
    for (const fs::directory_entry& other : fs::directory_iterator(folder, is_dir)) {
      const std::string o = other.path().filename().string();
      staging = staging || (StartsWith(o, Sibling(nested, ".staging-")) && IsTemporary(o));
    }
    if (!staging && !fs::is_directory(fs::symlink_status(folder / nested, is_dir)))
      continue;  // a user's *.lock
    try {
      locks.push_back(std::make_unique<FolderLock>((folder / nested).string(), option,
                                                   shown + "/" + nested, true));
    } catch (const FileError& error) {
      Fail(option, shown, std::string("holds a folder another run is writing: ") + error.what());
    }
  }
  return locks;
}

}  // namespace

FolderLock::FolderLock(const std::string& folder, const std::string& option,
                       const std::string& shown, bool probe) {
  const std::string& named = shown.empty() ? folder : shown;
  const fs::path path = Resolve(folder, option);
  std::error_code ec;
  const fs::path parent = path.parent_path();
  fs::create_directories(parent, ec);
  if (ec)
    Fail(option, named, "cannot create the folder " + parent.string() + " (" + ec.message() + ")");
  const fs::path lock = parent / Sibling(path.filename().string(), ".lock");
  fd_ = ::open(lock.c_str(), probe ? (O_RDONLY | O_CLOEXEC) : (O_RDWR | O_CREAT | O_CLOEXEC), 0644);
  if (fd_ < 0)
    Fail(option, named, "cannot write in " + parent.string() + " (" + std::strerror(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char pid[32] = {};
    const ssize_t n = ::pread(fd_, pid, sizeof pid - 1, 0);
    Release();
    if (err == EWOULDBLOCK) {
      const std::string holder =
          n > 0 ? " (process " + std::string(pid, static_cast<std::size_t>(n)) + ")" : "";
      Fail(option, named,
           "another shoal run is writing this folder" + holder +
               ": wait for it to end or choose another folder");
    }
    Fail(option, named, "cannot lock " + lock.string() + " (" + std::strerror(err) + ")");
  }
  if (probe) return;  // another run's lock file: held, not rewritten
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

OutputFolder::OutputFolder(std::string target, std::string writer, std::string option)
    : target_(std::move(target)), writer_(std::move(writer)), option_(std::move(option)) {
  if (target_.empty())
    Fail(option_, "''", "must name a folder (leave the option out for the default)");
  const fs::path path = Resolve(target_, option_);
  std::error_code ec;
  const fs::path cwd = fs::weakly_canonical(fs::current_path(ec), ec);
  if (!ec) {
    const auto [end, rest] = std::mismatch(path.begin(), path.end(), cwd.begin(), cwd.end());
    if (end == path.end())
      Fail(option_, target_, "is the working folder or contains it: name a folder below it");
  }
  const fs::path parent = path.parent_path();
  const bool exists = fs::exists(path, ec);
  if (exists && !fs::is_directory(path, ec)) Fail(option_, target_, "is not a folder");
  fs::create_directories(parent, ec);
  if (ec)
    Fail(option_, target_,
         "cannot create the folder " + parent.string() + " (" + ec.message() + ")");
  if (exists) {
    // A mount point cannot be renamed: say so now, not after the run.
    struct stat own {
    }, above{};
    if (::stat(path.c_str(), &own) == 0 && ::stat(parent.c_str(), &above) == 0 &&
        own.st_dev != above.st_dev) {
      Fail(option_, target_,
           "is a mount point, which cannot be replaced as a whole: name a folder inside it");
    }
  }
  const std::string name = path.filename().string();
  resolved_ = path.string();

  lock_ = std::make_unique<FolderLock>(path.string(), option_, target_);
  if (exists)
    LockNested(path, option_,
               target_);  // a nested run in progress: refused now (and at the commit)

  // Holding the lock, every staging or old folder of this target is a killed run's. An old
  // folder with no target is a replacement cut short between its two renames: it goes back.
  std::vector<fs::path> leftovers;
  for (const fs::directory_entry& e : fs::directory_iterator(parent, ec)) {
    const std::string entry = e.path().filename().string();
    if (entry.size() == name.size() + 1 + 9 + 16 && StartsWith(entry, Sibling(name, ".staging-")) &&
        IsTemporary(entry)) {
      leftovers.push_back(e.path());
    } else if (entry.size() == name.size() + 1 + 5 + 16 &&
               StartsWith(entry, Sibling(name, ".old-")) && IsTemporary(entry)) {
      std::error_code there_ec;
      if (!fs::exists(path, there_ec) && ::rename(e.path().c_str(), path.c_str()) == 0) continue;
      // The target exists again (a run made it since): the old folder's entries that it lacks
      // move into it; the old folder goes only once it is empty (never a copy lost).
      std::error_code move_ec;
      for (const fs::directory_entry& old : fs::directory_iterator(e.path(), move_ec)) {
        const fs::path into = path / old.path().filename();
        std::error_code into_ec;
        if (!fs::exists(fs::symlink_status(into, into_ec)))
          ::rename(old.path().c_str(), into.c_str());
      }
      std::error_code ignored;
      fs::remove(e.path(), ignored);  // fails, and keeps it, unless empty
    }
  }
  for (const fs::path& leftover : leftovers) {
    std::error_code ignored;
    fs::remove_all(leftover, ignored);
  }

  InstallHandlersOnce();
  // The staging folder as the user would name it when that is the same folder (messages and
  // files then show user paths), else absolute.
  fs::path given_parent = fs::path(target_).lexically_normal();
  given_parent = given_parent.has_filename() ? given_parent.parent_path()
                                             : given_parent.parent_path().parent_path();
  std::error_code same_ec;
  const bool same =
      fs::equivalent(given_parent.empty() ? fs::path(".") : given_parent, parent, same_ec) &&
      !same_ec;
  for (int attempt = 0; attempt < 8; ++attempt) {
    const std::string staged =
        Sibling(name, ".staging-" + Hex(Token() + static_cast<std::uint64_t>(attempt)));
    if (fs::create_directory(parent / staged, ec) && !ec) {
      staging_ = (same ? given_parent / staged : parent / staged).string();
      slot_ = Register((parent / staged).string());
      return;
    }
  }
  const std::string reason = ec ? ec.message() : "exists";
  lock_.reset();
  Fail(option_, target_,
       "cannot create a staging folder in " + parent.string() + " (" + reason + ")");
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
  try {
    CommitOrThrow();
  } catch (const FileError&) {
    throw;
  } catch (const std::exception& error) {  // std::filesystem errors and the like: a user's problem
    Fail(option_, target_, std::string("cannot replace the folder (") + error.what() + ")");
  }
}

void OutputFolder::CommitOrThrow() {
  const fs::path staged(staging_);
  const fs::path path(resolved_);
  std::vector<std::string> written;
  for (const fs::directory_entry& e : fs::directory_iterator(staged)) {
    const std::string n = e.path().filename().string();
    if (n != kManifest) written.push_back(n);
  }
  const auto wrote = [&](const std::string& n) {
    return std::find(written.begin(), written.end(), n) != written.end();
  };
  Manifest manifest;
  for (const std::string& n : written) manifest.emplace_back(writer_, n);

  std::error_code ec;
  const bool exists = fs::is_directory(path, ec);
  if (!exists && fs::exists(path, ec)) Fail(option_, target_, "is not a folder");
  std::vector<std::unique_ptr<FolderLock>> nested;
  if (exists) {
    nested = LockNested(path, option_, target_);
    // This command's earlier files go; everything else stays: other commands' files (simulate and
    // geometry share out/<scenario>), the user's, and folders nested in it.
    const Manifest before = ReadManifest(path);
    const auto mine_before = [&](const std::string& n) {
      // (An entry without a writer is from this rule's first version: taken as this command's.)
      return std::any_of(before.begin(), before.end(), [&](const auto& e) {
        return (e.first == writer_ || e.first.empty()) && e.second == n;
      });
    };
    for (const fs::directory_entry& e : fs::directory_iterator(path)) {
      const std::string n = e.path().filename().string();
      if (n == kManifest || wrote(n) || mine_before(n)) continue;
      if (IsTemporary(n) && !IsOrphanedOld(path, n)) continue;
      try {
        LinkTree(e.path(), staged / n);
      } catch (const std::exception& error) {
        Fail(option_, target_,
             "cannot keep " + e.path().string() + " in the new folder (" + error.what() + ")");
      }
      for (const auto& entry : before) {
        if (entry.second == n) manifest.push_back(entry);  // still another command's
      }
    }
  }
  std::sort(manifest.begin(), manifest.end(),
            [](const auto& a, const auto& b) { return a.second < b.second; });
  std::ostringstream text;
  for (const auto& [writer, n] : manifest) text << writer << '\t' << n << '\n';
  WriteFileAtomically((staged / kManifest).string(), text.str());
  if (exists) fs::permissions(staged, fs::status(path).permissions());  // the folder keeps its mode

  const SignalsHeld held;
  MarkCommitting(slot_);
  if (!exists) {
    if (::rename(staged.c_str(), path.c_str()) != 0) {
      Fail(option_, target_,
           std::string("cannot move the staging folder into place (") + std::strerror(errno) + ")");
    }
  } else if (::renameat2(AT_FDCWD, staged.c_str(), AT_FDCWD, path.c_str(), RENAME_EXCHANGE) != 0) {
    if (errno != EINVAL && errno != ENOSYS && errno != EOPNOTSUPP) {
      Fail(option_, target_,
           std::string("cannot replace the folder (") + std::strerror(errno) + ")");
    }
    // A file system without RENAME_EXCHANGE: two renames, the target missing in between (signals
    // held; after a SIGKILL there the next run puts the old folder back).
    const fs::path old =
        path.parent_path() / Sibling(path.filename().string(), ".old-" + Hex(Token()));
    if (::rename(path.c_str(), old.c_str()) != 0) {
      Fail(option_, target_,
           std::string("cannot move the old folder aside (") + std::strerror(errno) + ")");
    }
    if (::rename(staged.c_str(), path.c_str()) != 0) {
      const int err = errno;
      if (::rename(old.c_str(), path.c_str()) != 0) {
        Fail(option_, target_,
             std::string("cannot move the staging folder into place (") + std::strerror(err) +
                 "), and the old folder is now " + old.string());
      }
      Fail(option_, target_,
           std::string("cannot move the staging folder into place (") + std::strerror(err) + ")");
    }
    fs::remove_all(old, ec);
  }
  // After an exchange the staging name holds the old tree.
  committed_ = true;
  std::error_code ignored;
  fs::remove_all(staged, ignored);
  Unregister(slot_);
  lock_.reset();
}

}  // namespace shoal::io
