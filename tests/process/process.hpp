#pragma once
// Running the real executables from tests: commands under a time limit, background runs
// of scripts/run, and the run directory's files.
#include <sys/types.h>

#include <string>

namespace cgc::test {

/// Exit status and combined stdout+stderr of a finished command.
struct Finished {
  int status = -1;  ///< exit code; 124 when `timeout` killed it
  std::string output;
};

/// Runs `command` through /bin/sh with a wall-clock limit (coreutils timeout).
Finished run_command(const std::string& command, int limit_seconds = 300);

/// The coupler executable, scripts/run, and a scene, by path.
std::string coupler_exe();
std::string run_script();
/// A command running scripts/`name` on this build.
std::string script(const std::string& name);
std::string scene_path(const std::string& name);

/// A fresh empty directory under the test temp dir.
std::string fresh_dir(const std::string& name);

/// Reads a whole file ("" when missing).
std::string read_file(const std::string& path);
/// Writes `text` to `path` (replacing it).
void write_file(const std::string& path, const std::string& text);

/// A tcp port on 127.0.0.1 that nothing listens on now.
int free_tcp_port();

/// The number after `"key": ` in a summary.json text, searched after `"object": ` when
/// `object` is given (the first match; NaN when missing). A minimal reader of the test's own.
double json_number(const std::string& json, const std::string& key, const std::string& object = "");

/// scripts/run started in the background (its own process group); with `whole_command`,
/// `args` is the whole shell command instead (e.g. "exec .../dem_service --connect ...",
/// whose pid() is then the program's).
class BackgroundRun {
 public:
  BackgroundRun(const std::string& args, const std::string& log_path, bool whole_command = false);
  ~BackgroundRun();
  /// Waits up to `seconds` for it to end; returns the exit code, or -1 if still running.
  int wait(double seconds);
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
};

/// Waits up to `seconds` until `path` exists and contains `text`.
bool wait_for_text(const std::string& path, const std::string& text, double seconds);

/// True while process `pid` exists (and is not a zombie we own).
bool alive(pid_t pid);

}  // namespace cgc::test
