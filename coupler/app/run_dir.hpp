#pragma once
// The run directory (--out): created when missing, locked for the life of the coupler so
// that a second run cannot write into it at the same time, and never mixed up: a directory
// that holds a run (run.h5, summary.json or checkpoint.h5) is refused unless the run is to
// be replaced (--overwrite: the old run's files are removed first) or continued (--resume).
#include <string>

namespace cgc::coupler {

enum class RunDirMode { kNew, kOverwrite, kResume };

class RunDirectory {
 public:
  /// Creates and locks `path`. Throws InputError on "--out" (exit 2) when it cannot be
  /// created, another process holds its lock (naming its pid), or it holds a run and `mode`
  /// is kNew; on "--resume" when `mode` is kResume and it holds no run. `check_only`: the
  /// same checks, but nothing is removed (coupler --check).
  RunDirectory(const std::string& path, RunDirMode mode, bool check_only = false);
  ~RunDirectory();
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int lock_fd_ = -1;
};

}  // namespace cgc::coupler
