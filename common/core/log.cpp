#include "core/log.hpp"

#include <cstdio>
#include <mutex>

#include "core/error.hpp"

namespace cgc::log {
namespace {
std::string g_role = "cgcosim";
Level g_level = Level::kInfo;
std::mutex g_mutex;
}  // namespace

void init(std::string role, Level level) {
  g_role = std::move(role);
  g_level = level;
}

Level parse_level(const std::string& text, const std::string& field) {
  if (text == "debug") return Level::kDebug;
  if (text == "info") return Level::kInfo;
  if (text == "warn") return Level::kWarn;
  if (text == "error") return Level::kError;
  throw InputError(field, "log level '" + text + "' is not one of debug, info, warn, error");
}

void write(Level level, const std::string& line) {
  if (level < g_level) return;
  static const char* names[] = {"debug", "info", "warn", "error"};
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "[%s] %s: %s\n", g_role.c_str(), names[static_cast<int>(level)],
               line.c_str());
  std::fflush(stderr);
}

}  // namespace cgc::log
