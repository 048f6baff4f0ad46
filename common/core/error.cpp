#include "core/error.hpp"

namespace cgc {

InputError::InputError(std::string field, const std::string& what)
    : std::runtime_error(field.empty() ? what : field + ": " + what),
      field_(std::move(field)),
      message_(what) {}

void assertion_failed(const char* expr, const char* file, int line, const std::string& msg) {
  throw RunError(std::string("internal check failed: ") + expr + " (" + file + ":" +
                 std::to_string(line) + "): " + msg);
}

}  // namespace cgc
