#pragma once
// A run's private temporary folder, under --out: DIR/.stewie-tmp/<pid>-<n>/. Everything a run
// writes before its report is whole (an envelope's streamed rows, the PIL link's FIFOs) goes
// there, never to the system's /tmp, so a large run fills the disk the user chose and a kill
// leaves nothing behind elsewhere.
//
// The folder holds a lock file, locked (flock) for as long as the run lives. The kernel lets go
// of the lock when the process dies however it dies (SIGKILL too), so the next run into the same
// --out can tell a dead run's folder from a live one's and removes the dead ones.

#include <string>

namespace stewie::studies {

class ScratchDir {
 public:
  /// Makes DIR/.stewie-tmp/<pid>-<n>/ and points TMPDIR at it for this process (and its
  /// children), after removing the folders of runs that are no longer alive. Throws
  /// std::runtime_error when the folder cannot be made (with the path and the reason).
  explicit ScratchDir(const std::string& out_dir);
  /// Removes the folder and restores TMPDIR.
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::string& path() const { return path_; }
  /// How many dead runs' folders the constructor removed.
  int stale_removed() const { return stale_removed_; }

 private:
  std::string path_;
  std::string previous_tmpdir_;
  std::string created_out_;  ///< --out, when this run made it
  bool had_tmpdir_ = false;
  int lock_fd_ = -1;
  int stale_removed_ = 0;
};

}  // namespace stewie::studies
