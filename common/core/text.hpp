#pragma once
// Numbers as text, in one place: exact (reads back to the same double: input files of
// other programs, XDMF) or to a few significant digits (messages).
#include <cstdio>
#include <string>

namespace cgc {

/// `v` with 17 significant digits: parsing the text gives back the same double.
inline std::string exact_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

/// `v` to `digits` significant digits (%g), for messages.
inline std::string short_text(double v, int digits = 3) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

}  // namespace cgc
