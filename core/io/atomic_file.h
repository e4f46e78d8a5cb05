#pragma once
/// @file
/// Whole-file writes that readers can never observe half-done.

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

#include "core/common/validate.h"

namespace shoal::io {

/// A file that cannot be written or read: a user error (the CLI exits 2), naming the path and
/// the OS error.
class FileError : public ParameterError {
 public:
  using ParameterError::ParameterError;
};

/// The largest file any reader accepts (scenarios, certificates): 16 MiB.
inline constexpr std::size_t kMaxInputBytes = std::size_t{16} << 20;

/// The whole file at `path`, read in chunks and refused as soon as more than `max_bytes` have
/// been read (so FIFOs, /dev/zero and /proc files cannot make it grow without bound), or when
/// the path is a directory or cannot be opened.
/// @throws FileError "<path>: cannot read the <what> (<reason>)".
std::string ReadFileLimited(const std::string& path, const std::string& what,
                            std::size_t max_bytes = kMaxInputBytes);

/// Checks before a long job that `folder` can be created (if missing) and written: makes it and
/// writes and removes a probe file there.
/// @throws FileError naming the folder and the OS error.
void RequireWritableFolder(const std::string& folder, const std::string& option);

/// Writes `content` to `path` through a temporary file in the same folder and a rename,
/// so a reader never sees a half-written file. Creates missing parent folders.
///
/// The temporary file is named `.<file name>.tmp-<random hex>` and is removed again
/// if any step fails. An existing file at `path` is replaced. The data is flushed to
/// the OS but not fsync'ed, so the guarantee is against concurrent readers and
/// crashes of this process, not against power loss.
/// @param path File to create or replace.
/// @param content Bytes to write (written verbatim, no newline translation).
/// @throws FileError naming the path and the OS error if writing fails.
void WriteFileAtomically(const std::string& path, const std::string& content);

/// WriteFileAtomically in pieces, for files too large to hold in memory (a big formation's
/// timeseries.csv): the temporary file is created at construction, Append adds bytes, Commit
/// flushes, closes and renames it into place. Until Commit a reader sees the old file (or none);
/// a writer destroyed before Commit removes its temporary file. Not copyable or movable.
class AtomicFileWriter {
 public:
  /// Creates missing parent folders and the temporary file `.<file name>.tmp-<random hex>`.
  /// @throws FileError naming the path and the OS error.
  explicit AtomicFileWriter(std::string path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  AtomicFileWriter(AtomicFileWriter&&) = delete;
  AtomicFileWriter& operator=(AtomicFileWriter&&) = delete;

  /// @pre Commit has not been called. @throws FileError naming the path and the OS error.
  void Append(std::string_view bytes);
  /// @pre Commit has not been called. @throws FileError naming the path and the OS error (the
  ///   temporary file is then removed and the target left as it was).
  void Commit();

 private:
  [[noreturn]] void Fail(int err, const std::string& what);

  std::string path_;
  std::string temp_path_;
  std::FILE* file_{nullptr};
};

}  // namespace shoal::io
