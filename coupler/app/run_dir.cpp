#include "app/run_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/log.hpp"

namespace cgc::coupler {
namespace {

void make_dirs(const std::string& path) {
  std::string partial;
  for (std::size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!partial.empty() && mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST)
        throw InputError("--out", "cannot create directory '" + partial + "': " + std::strerror(errno));
    }
    if (i < path.size()) partial += path[i];
  }
}

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

/// The files of a run in its directory (the logs of scripts/run are the caller's).
const char* const kRunFiles[] = {"run.h5", "summary.json", "checkpoint.h5", "run.xdmf", "bed.h5",
                                 "checkpoint.h5.tmp", "summary.json.tmp", "run.xdmf.tmp"};

/// What summary.json says of the run in `dir` ("status" and "scene"), for messages.
std::string describe_run(const std::string& dir) {
  std::ifstream f(dir + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(f, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("status")) return "a run";
  return "the run of scene '" + j.value("scene", std::string()) + "' (status " + j.value("status", std::string()) + ")";
}

}  // namespace

RunDirectory::RunDirectory(const std::string& path, RunDirMode mode, bool check_only) : path_(path) {
  make_dirs(path_);
  const std::string lock = path_ + "/.lock";
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) throw InputError("--out", "cannot open '" + lock + "': " + std::strerror(errno));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    char pid[32] = {};
    (void)!::pread(lock_fd_, pid, sizeof pid - 1, 0);
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw InputError("--out", "another run (pid " + std::string(pid[0] ? pid : "?") + ") is writing into '" + path_ +
                                  "'; wait for it, stop it, or give another --out");
  }
  const std::string me = std::to_string(getpid());
  if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, me.data(), me.size(), 0) < 0)
    log::warn("cannot write the pid into ", lock);  // the lock holds without it

  bool holds_run = false;
  for (const char* f : {"run.h5", "summary.json", "checkpoint.h5"}) holds_run = holds_run || exists(path_ + "/" + f);
  switch (mode) {
    case RunDirMode::kNew:
      if (holds_run)
        throw InputError("--out", "'" + path_ + "' holds " + describe_run(path_) +
                                      ": give --overwrite to replace it, --resume to continue it from its "
                                      "checkpoint, or another --out");
      break;
    case RunDirMode::kOverwrite:
      if (check_only) break;
      if (holds_run) log::info("replacing ", describe_run(path_), " in ", path_, " (--overwrite)");
      for (const char* f : kRunFiles) {
        const std::string file = path_ + "/" + f;
        if (exists(file) && std::remove(file.c_str()) != 0)
          throw InputError("--overwrite", "cannot remove '" + file + "': " + std::strerror(errno));
      }
      break;
    case RunDirMode::kResume:
      if (!exists(path_ + "/checkpoint.h5"))
        throw InputError("--resume", "'" + path_ + "' holds no checkpoint.h5 to continue (a run writes one with "
                                     "run.checkpoint_interval, and on SIGINT or SIGTERM)");
      break;
  }
}

RunDirectory::~RunDirectory() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock
}

}  // namespace cgc::coupler
