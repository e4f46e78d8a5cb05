#pragma once
/// @file
/// Whole-file writes that readers can never observe half-done.

#include <cstddef>
#include <string>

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
std::string ReadFileLimited(const std::string& path, const std::string& what, std::size_t max_bytes = kMaxInputBytes);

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

}  // namespace shoal::io
