#include "process.hpp"

#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

namespace cgc::test {

Finished run_command(const std::string& command, int limit_seconds) {
  Finished f;
  const std::string full = "timeout -k 5 " + std::to_string(limit_seconds) + " " + command + " 2>&1";
  FILE* p = popen(full.c_str(), "r");
  if (p == nullptr) return f;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) f.output.append(buf.data(), n);
  const int st = pclose(p);
  f.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return f;
}

std::string coupler_exe() { return std::string(CGC_BINARY_DIR) + "/coupler/coupler"; }
std::string script(const std::string& name) {
  return "env BUILD_DIR=" + std::string(CGC_BINARY_DIR) + " " + CGC_SOURCE_DIR + "/scripts/" + name;
}
std::string run_script() { return script("run"); }
std::string scene_path(const std::string& name) { return std::string(CGC_SOURCE_DIR) + "/scenes/" + name; }

std::string fresh_dir(const std::string& name) {
  const std::string d = testing::TempDir() + "cgc_" + std::to_string(getpid()) + "_" + name;
  run_command("rm -rf '" + d + "'");
  mkdir(d.c_str(), 0755);
  return d;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

int free_tcp_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    close(fd);
    return 0;
  }
  close(fd);
  return ntohs(a.sin_port);
}

BackgroundRun::BackgroundRun(const std::string& args, const std::string& log_path, bool whole_command) {
  pid_ = fork();
  if (pid_ == 0) {
    setpgid(0, 0);
    const std::string cmd = (whole_command ? args : run_script() + " " + args) + " >'" + log_path + "' 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
}

BackgroundRun::~BackgroundRun() {
  if (pid_ > 0 && status_ < 0) {
    kill(-pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
}

int BackgroundRun::wait(double seconds) {
  if (status_ >= 0) return status_;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    int st = 0;
    if (waitpid(pid_, &st, WNOHANG) == pid_) {
      status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      return status_;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

bool wait_for_text(const std::string& path, const std::string& text, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (read_file(path).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

bool alive(pid_t pid) {
  if (kill(pid, 0) != 0) return false;
  // A zombie still answers kill(0): look at its state.
  const std::string stat = read_file("/proc/" + std::to_string(pid) + "/stat");
  const auto close = stat.rfind(')');
  return close == std::string::npos || close + 2 >= stat.size() || stat[close + 2] != 'Z';
}

double json_number(const std::string& json, const std::string& key, const std::string& object) {
  std::size_t from = 0;
  if (!object.empty()) {
    from = json.find("\"" + object + "\": ");
    if (from == std::string::npos) return std::nan("");
  }
  const std::string tag = "\"" + key + "\": ";
  const auto at = json.find(tag, from);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + at + tag.size(), nullptr);
}

}  // namespace cgc::test
