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
  FolderLock(const std::string& folder, const std::string& option, const std::string& shown = "");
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
/// - takes an exclusive lock on `<parent>/.<name>.lock` (flock; released when the process ends,
///   however it ends), and refuses with FileError if another run holds it;
/// - removes what killed runs left beside the target (`.<name>.staging-*`, `.<name>.old-*`);
/// - creates an empty staging folder `<parent>/.<name>.staging-<random hex>`, where the run
///   writes every file (`staging()`).
///
/// `Commit()` puts the staging folder in the target's place in one rename (Linux
/// `renameat2(RENAME_EXCHANGE)` when the target exists, so readers see the old folder or the new
/// one, never a mix), then removes the old tree. It first writes `.shoal-files` (the names of the
/// run's top-level entries) into the staging folder. Entries of the old target that no shoal run
/// wrote (not named in the old `.shoal-files`, not replaced by this run, not a temporary of an
/// earlier version) are carried over as hard links, so a user's own files and the output folders
/// of other commands nested in it (`out/S1/tune`, `out/S1/montecarlo`) survive. A folder without
/// `.shoal-files` (written before this rule, or the user's own) keeps everything this run does
/// not replace.
///
/// A run that is not committed (an exception, an early return) removes its staging folder in the
/// destructor, leaving the target as it was. SIGINT, SIGTERM and SIGHUP remove every open
/// staging folder (async-signal-safe system calls only) and then end the process as the signal
/// would; a handler a command installs itself (tune's Ctrl-C) takes precedence while it is
/// installed. A run killed with SIGKILL leaves its staging folder, removed by the next run into
/// the same target.
///
/// Not movable or copyable; one object per target. Not for a folder that contains the current
/// working directory (refused), nor for concurrent writers that bypass the lock.
class OutputFolder {
 public:
  /// @param target The folder the run's files end up in; created when committed.
  /// @param option The command-line option that named it, for messages ("--out").
  /// @throws FileError naming the option, the folder and the OS error when the parent cannot be
  ///   created or written, the target is not a folder, contains the working directory, or is
  ///   locked by another run.
  explicit OutputFolder(std::string target, std::string option = "--out");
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
  /// @throws FileError if a rename or a carried-over link fails; the target is then unchanged.
  void Commit();

 private:
  std::string target_;
  std::string option_;
  std::string staging_;
  std::string resolved_;  // the target as an absolute, normalised path (a symbolic link followed)
  std::unique_ptr<FolderLock> lock_;
  int slot_{-1};  // index in the signal handler's table of open staging folders
  bool committed_{false};
};

}  // namespace shoal::io
