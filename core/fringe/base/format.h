// Formatting for error messages.
#pragma once

#include <cstdio>
#include <string>

namespace fringe {

// Shortest round-trip-ish rendering of a number ("%g"), e.g. 5e-07, 0.001.
inline std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The same to `digits` significant digits ("%.*g"), e.g. 0.0031.
inline std::string FormatNumber(double v, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace fringe
