#pragma once
/// @file
/// A command's whole output folder, replaced in one step (issue 21, "whole-run atomicity").

#include <memory>
#include <string>

namespace shoal::io {

/// An exclusive lock on a folder's name: `<parent>/.<name>.lock`, held with flock until the
/// object is destroyed or the process ends (however it ends). The lock file holds the holder's
/// process id and stays behind (removing it would race with the next run).
class FolderLock {
 public:
  /// @param folder The folder (it need not exist; its parent is created).
  /// @param option The option that named it, for messages.
  /// @param shown The folder as the user named it, for messages (default: `folder`).
  /// @throws FileError naming the option and the folder when the parent cannot be created or
  ///   written, or another process holds the lock ("another shoal run is writing this folder").
  /// @param probe Lock an existing lock file without creating or rewriting it (another run's).
  FolderLock(const std::string& folder, const std::string& option, const std::string& shown = "",
             bool probe = false);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  FolderLock(FolderLock&&) = delete;
  FolderLock& operator=(FolderLock&&) = delete;
  void Release();

 private:
  int fd_{-1};
};

/// The output folder of one run, written as a whole or not at all.
///
/// Construction (before any long work, so an unusable folder is a user error up front):
/// - resolves the target (symbolic links followed, so the folder a link names is replaced and the
///   link stays; ".." as the kernel resolves it) and refuses a target that is a file, a mount
///   point (it cannot be renamed), or the working folder or one containing it;
/// - takes the lock of the target (FolderLock), and refuses while a run holds the lock of a
///   folder nested in it (out/S1/tune in out/S1);
/// - removes what killed runs left beside the target (`.<name>.staging-<hex>`), and puts back an
///   old folder (`.<name>.old-<hex>`) that a replacement cut short left without a target;
/// - creates an empty staging folder `<parent>/.<name>.staging-<hex>`, where the run writes
///   every file (`staging()`).
///
/// `Commit()` puts the staging folder in the target's place in one rename (Linux
/// `renameat2(RENAME_EXCHANGE)` when the target exists, so readers see the old folder or the new
/// one, never a mix), then removes the old tree. The old folder's entries that this command did
/// not write the last time and does not write now are carried over as hard links: other
/// commands' files (simulate and geometry share out/<scenario>), a user's own files, and the
/// output folders nested in it. `.shoal-files` records, for each entry, the command that wrote
/// it. The folder keeps its permissions. The locks of nested folders are held during the
/// replacement. On a file system without RENAME_EXCHANGE it is two renames with SIGINT, SIGTERM
/// and SIGHUP held back between them.
///
/// A run that is not committed (an exception, an early return) removes its staging folder in the
/// destructor, leaving the target as it was. SIGINT, SIGTERM and SIGHUP remove every open
/// staging folder (async-signal-safe system calls only) and then end the process as the signal
/// would; a handler a command installs itself (tune's Ctrl-C) takes precedence while it is
/// installed. A run killed with SIGKILL leaves its staging folder, removed by the next run into
/// the same target.
///
/// The parent folder must be writable (the lock and the staging folder live there). Not movable
/// or copyable; one object per target.
class OutputFolder {
 public:
  /// @param target The folder the run's files end up in; created when committed.
  /// @param writer The command writing it ("simulate"): its earlier files in the folder are
  ///   replaced, other commands' files are kept (simulate and geometry share out/<scenario>).
  /// @param option The command-line option that named it, for messages ("--out").
  /// @throws FileError naming the option, the folder and the OS error when the parent cannot be
  ///   created or written, the target is not a folder, is a mount point, contains the working
  ///   directory, or it or a folder nested in it is locked by another run.
  OutputFolder(std::string target, std::string writer, std::string option = "--out");
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  OutputFolder(OutputFolder&&) = delete;
  OutputFolder& operator=(OutputFolder&&) = delete;

  /// The folder to write into until Commit().
  const std::string& staging() const { return staging_; }
  /// The folder as the user named it.
  const std::string& target() const { return target_; }
  /// `path` (inside staging()) as it will be named after Commit(); other paths unchanged.
  std::string Final(const std::string& path) const;

  /// Moves the staging folder into the target's place (see the class comment).
  /// @throws FileError if a carried-over link, a nested lock or a rename fails; the target is
  ///   then unchanged (or, if even the way back failed, the message names where the old folder is).
  void Commit();

 private:
  void CommitOrThrow();

  std::string target_;
  std::string writer_;
  std::string option_;
  std::string staging_;
  std::string resolved_;  // the target as an absolute, normalised path (a symbolic link followed)
  std::unique_ptr<FolderLock> lock_;
  int slot_{-1};  // index in the signal handler's table of open staging folders
  bool committed_{false};
};

}  // namespace shoal::io
