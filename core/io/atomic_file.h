#pragma once
/// @file
/// Whole-file writes that readers can never observe half-done.

#include <string>

namespace shoal::io {

/// Writes `content` to `path` through a temporary file in the same folder and a rename,
/// so a reader never sees a half-written file. Creates missing parent folders.
///
/// The temporary file is named `.<file name>.tmp-<random hex>` and is removed again
/// if any step fails. An existing file at `path` is replaced. The data is flushed to
/// the OS but not fsync'ed, so the guarantee is against concurrent readers and
/// crashes of this process, not against power loss.
/// @param path File to create or replace.
/// @param content Bytes to write (written verbatim, no newline translation).
/// @throws std::runtime_error naming the path and the OS error if writing fails.
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace shoal::io
