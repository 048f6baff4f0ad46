#pragma once
// Two error tiers (STYLE.md): bad input (exit 2, names the field and its allowed range)
// and a failed run or broken invariant (exit 1, says why).
#include <stdexcept>
#include <string>

namespace cgc {

/// Exit codes of every cgcosim executable.
/// kExitInterrupted: stopped by SIGINT or SIGTERM, after writing a checkpoint (128 + SIGINT,
/// the shell's convention).
enum ExitCode : int { kExitOk = 0, kExitRunFailed = 1, kExitBadInput = 2, kExitInterrupted = 130 };

/// Bad input: a scene field out of range, a wrong type, an unknown key. Exit code 2.
class InputError : public std::runtime_error {
 public:
  /// `field` is the dotted scene path (e.g. "gas.density"); `what` says what is allowed.
  InputError(std::string field, const std::string& what);
  const std::string& field() const { return field_; }
  /// What is wrong, without the field (what() is "field: message").
  const std::string& message() const { return message_; }

 private:
  std::string field_, message_;
};

/// A run that cannot go on: a service vanished, a solver diverged, an invariant broke.
/// Exit code 1.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws RunError with file and line when `cond` is false (checked in Release too).
[[noreturn]] void assertion_failed(const char* expr, const char* file, int line,
                                   const std::string& msg);

}  // namespace cgc

#define CGC_ASSERT(cond, msg)                                       \
  do {                                                              \
    if (!(cond)) ::cgc::assertion_failed(#cond, __FILE__, __LINE__, (msg)); \
  } while (0)
