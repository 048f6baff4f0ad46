#pragma once
// Minimal line logger: every line goes to stderr prefixed with the process role, so the
// interleaved output of three processes stays readable.
#include <sstream>
#include <string>

namespace cgc::log {

enum class Level { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3 };

/// Sets the prefix (e.g. "dem") and the lowest level printed.
void init(std::string role, Level level = Level::kInfo);
/// Parses "debug|info|warn|error"; throws InputError naming `field` otherwise.
Level parse_level(const std::string& text, const std::string& field);
void write(Level level, const std::string& line);

template <typename... Args>
void info(const Args&... args) {
  std::ostringstream s;
  (s << ... << args);
  write(Level::kInfo, s.str());
}
template <typename... Args>
void warn(const Args&... args) {
  std::ostringstream s;
  (s << ... << args);
  write(Level::kWarn, s.str());
}
template <typename... Args>
void error(const Args&... args) {
  std::ostringstream s;
  (s << ... << args);
  write(Level::kError, s.str());
}
template <typename... Args>
void debug(const Args&... args) {
  std::ostringstream s;
  (s << ... << args);
  write(Level::kDebug, s.str());
}

}  // namespace cgc::log
